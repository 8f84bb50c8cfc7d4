"""Wrappers: the stability shield and the Safety-Gymnasium step API."""

from crane_gym.wrappers.safety_api import SafetyGymnasiumStepAPI
from crane_gym.wrappers.shield import SafetyFilter, ShieldReport, StabilityShield

__all__ = ["SafetyFilter", "SafetyGymnasiumStepAPI", "ShieldReport", "StabilityShield"]
