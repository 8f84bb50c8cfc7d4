"""Wrappers: the Safety-Gymnasium step API (and, with issue 5, the stability shield)."""

from crane_gym.wrappers.safety_api import SafetyGymnasiumStepAPI

__all__ = ["SafetyGymnasiumStepAPI"]
