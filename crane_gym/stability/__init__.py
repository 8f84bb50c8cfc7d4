"""Analytic tip-over stability (numpy only): geometry, force-angle margin, pseudo-dynamic
worst cases and maximum payload (model doc, sections 2-5)."""

from crane_gym.stability.margin import MarginResult, force_angle_margin
from crane_gym.stability.max_payload import MaxPayload, max_payload, worst_beta_max_payload
from crane_gym.stability.model import StabilityModel
from crane_gym.stability.pseudo_dynamic import (
    Circular,
    Luff,
    Motion,
    Slew,
    Static,
    Straight,
    make_motion,
    pseudo_dynamic_margin,
    worst_case,
)
from crane_gym.stability.wrench import net_wrench

__all__ = [
    "Circular",
    "Luff",
    "MarginResult",
    "MaxPayload",
    "Motion",
    "Slew",
    "StabilityModel",
    "Static",
    "Straight",
    "force_angle_margin",
    "make_motion",
    "max_payload",
    "net_wrench",
    "pseudo_dynamic_margin",
    "worst_beta_max_payload",
    "worst_case",
]
