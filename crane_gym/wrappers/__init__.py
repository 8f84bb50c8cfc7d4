"""Wrappers: the stability shield and the Safety-Gymnasium step API."""

from crane_gym.wrappers.safety_api import SafetyGymnasiumStepAPI
from crane_gym.wrappers.shield import SafetyFilter, ShieldReport, ShieldState, StabilityShield, VectorStabilityShield

__all__ = [
    "SafetyFilter",
    "SafetyGymnasiumStepAPI",
    "ShieldReport",
    "ShieldState",
    "StabilityShield",
    "VectorStabilityShield",
]
