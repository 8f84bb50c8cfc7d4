"""Gymnasium environments."""

from crane_gym.envs.mobile_boom_crane import ActionLimits, MobileBoomCraneEnv

__all__ = ["ActionLimits", "MobileBoomCraneEnv"]
