"""Simulation settings: time step, solver, actuator limits (SI units, radians)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from crane_gym.configio import ConfigError, as_float, load, reject_unknown


@dataclass(frozen=True)
class SimConfig:
    """Fixed-step PyBullet settings and the limits of the driven motions.

    Rates and ranges saturate: a commanded acceleration stops acting when a speed or
    rate limit is reached, and the luff rate is cut to ``sqrt(2 luff_accel_max d)``
    at a distance ``d`` from either end of its range, so the boom brakes to a stop at
    the limit instead of hitting it. Commands beyond the ``*_max`` accelerations are
    errors, not clipped.
    """

    dt: float = 1.0 / 240.0  #: physics time step [s]
    solver_iterations: int = 20  #: constraint solver iterations per step
    speed_max: float = 3.0  #: |v| of the front axle [m/s]
    steer_max: float | None = None  #: |gamma| [rad]; None: the crane's gamma_max
    slew_rate_max: float = 1.2  #: |beta'| [rad/s]
    luff_min: float = 0.0  #: lowest luff angle [rad] (down to -pi/4: below horizontal)
    luff_max: float = math.radians(80.0)  #: highest luff angle [rad]
    luff_rate_max: float = 0.6  #: |alpha'| [rad/s]
    accel_max: float = 3.0  #: |commanded base acceleration| [m/s^2]
    steer_rate_max: float = 1.0  #: |commanded steering rate| [rad/s]
    slew_accel_max: float = 2.0  #: |commanded slew acceleration| [rad/s^2]
    luff_accel_max: float = 1.0  #: |commanded luff acceleration| [rad/s^2], also the braking at the range ends
    fixed_cart: bool = False  #: lock heave, pitch and roll (to test the pendulum alone)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "solver_iterations":
                if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                    raise ConfigError(f.name, f"expected a positive integer, got {value!r}")
            elif f.name == "fixed_cart":
                if not isinstance(value, bool):
                    raise ConfigError(f.name, f"expected true or false, got {value!r}")
            elif not (f.name == "steer_max" and value is None):
                object.__setattr__(self, f.name, as_float(value, f.name))
        for name in (
            "dt",
            "speed_max",
            "slew_rate_max",
            "luff_rate_max",
            "accel_max",
            "steer_rate_max",
            "slew_accel_max",
            "luff_accel_max",
        ):
            if getattr(self, name) <= 0.0:
                raise ConfigError(name, f"must be positive, got {getattr(self, name)}")
        if self.dt > 0.01:
            raise ConfigError("dt", f"time step {self.dt} s is too coarse for the tyre springs (<= 0.01 s)")
        if self.steer_max is not None and not 0.0 < self.steer_max < math.pi / 2:
            raise ConfigError("steer_max", f"must lie in (0, pi/2) rad, got {self.steer_max}")
        if not -math.pi / 4 <= self.luff_min < self.luff_max <= math.pi / 2:
            raise ConfigError(
                "luff_max", f"need -pi/4 <= luff_min < luff_max <= pi/2 rad, got {self.luff_min}, {self.luff_max}"
            )

    def replace(self, **changes: Any) -> SimConfig:
        reject_unknown(changes, [f.name for f in dataclasses.fields(self)], "SimConfig")
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_yaml(cls, path: str | Path) -> SimConfig:
        """``configs/sim/*.yaml`` (:func:`crane_gym.configio.load`)."""
        return load(cls, path)
