"""Reduced-order crane dynamics, batched, numpy only (model doc, section 8): the specified
motion shared with the PyBullet sim, the nonlinear driven pendulum and the quasi-static
wheel loads. The engine of the fast vector env."""

from crane_gym.dynamics.drive import ZERO_COMMAND, Command, Drive, DriveLimits, MotionLimits
from crane_gym.dynamics.model import (
    Loads,
    Readout,
    ReducedCrane,
    StepOutcome,
    far_wheel_reserves,
    wheel_forces_push_only,
)
from crane_gym.dynamics.pendulum import Pendulum

__all__ = [
    "ZERO_COMMAND",
    "Command",
    "Drive",
    "DriveLimits",
    "Loads",
    "MotionLimits",
    "Pendulum",
    "Readout",
    "ReducedCrane",
    "StepOutcome",
    "far_wheel_reserves",
    "wheel_forces_push_only",
]
