"""Gymnasium environments: the PyBullet env and its fast (reduced-order, batched) twin."""

from crane_gym.envs.fast import MobileBoomCraneFastEnv, MobileBoomCraneFastVecEnv
from crane_gym.envs.mobile_boom_crane import ActionLimits, MobileBoomCraneEnv

__all__ = ["ActionLimits", "MobileBoomCraneEnv", "MobileBoomCraneFastEnv", "MobileBoomCraneFastVecEnv"]
