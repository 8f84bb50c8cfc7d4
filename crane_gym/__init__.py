"""crane_gym: safe and fast control of a mobile boom crane (Gymnasium + PyBullet)."""

from crane_gym.params import CraneParams

__all__ = ["CraneParams"]
__version__ = "0.1.0"
