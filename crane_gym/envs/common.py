"""What the PyBullet env and the fast vector env share: the arguments, their parsing,
the action scaling and the observation encoding (no simulator here)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from crane_gym.configio import ConfigError, as_float, reject_unknown
from crane_gym.dynamics.drive import DriveLimits
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.tasks import RewardWeights, StartDistribution, SuccessCriteria

#: Bound of every (scaled) observation entry; values beyond are clipped.
OBS_BOUND = 10.0
#: The payload-to-target vector is observed in units of this many metres.
TARGET_SCALE = 10.0
#: The payload velocity is observed in units of this many m/s.
PAYLOAD_VELOCITY_SCALE = 3.0
#: Physics step of the simulation [s]; the fast model's substep by default.
PHYSICS_DT = 1.0 / 240.0


@dataclass(frozen=True)
class ActionLimits:
    """What an action of +-1 means, and the limits of the driven motion (SI, rad)."""

    accel: float = 2.0  #: base (front-axle) acceleration [m/s^2]
    steer_rate: float = 0.5  #: steering rate [rad/s]
    slew_accel: float = 1.0  #: [rad/s^2]
    luff_accel: float = 0.5  #: [rad/s^2]
    speed_max: float = 3.0  #: |v| [m/s]
    steer_max: float = 0.35  #: |gamma| [rad]
    slew_rate_max: float = 1.2  #: [rad/s]
    luff_min: float = 0.0  #: [rad]
    luff_max: float = math.radians(80.0)  #: [rad]
    luff_rate_max: float = 0.6  #: [rad/s]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_float(getattr(self, f.name), f"limits.{f.name}")
            if value <= 0.0 and f.name != "luff_min":
                raise ConfigError(f"limits.{f.name}", f"must be positive, got {value}")
            object.__setattr__(self, f.name, value)

    @property
    def scale(self) -> np.ndarray:
        """Accelerations of an action of +1: (v', gamma', beta'', alpha'')."""
        return np.array([self.accel, self.steer_rate, self.slew_accel, self.luff_accel])

    def drive_limits(self, dt: float) -> DriveLimits:
        """The driven motion's saturations at step ``dt`` (the luff brakes at ``luff_accel``)."""
        return DriveLimits(
            dt, self.speed_max, self.slew_rate_max, self.luff_min, self.luff_max, self.luff_rate_max, self.luff_accel
        )

    def sim_config(self, dt: float) -> Any:
        """The PyBullet simulation's ``SimConfig`` with these limits."""
        from crane_gym.sim.config import SimConfig

        return SimConfig(
            dt=dt,
            speed_max=self.speed_max,
            steer_max=self.steer_max,
            slew_rate_max=self.slew_rate_max,
            luff_min=self.luff_min,
            luff_max=self.luff_max,
            luff_rate_max=self.luff_rate_max,
            accel_max=self.accel,
            steer_rate_max=self.steer_rate,
            slew_accel_max=self.slew_accel,
            luff_accel_max=self.luff_accel,
        )


def typed(cls: type, value: Any, name: str) -> Any:
    """An instance of ``cls`` from itself, a mapping of its fields, or None (defaults)."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        reject_unknown(value, [f.name for f in fields(cls)], name)
        return cls(**value)
    raise ConfigError(name, f"expected a {cls.__name__} or a mapping, got {type(value).__name__}")


def value_range(value: Any, name: str, low: float) -> tuple[float, float]:
    """(low, high) of two numbers with ``low`` <= low <= high, else ConfigError naming ``name``."""
    try:
        lo, hi = (as_float(v, name) for v in value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(name, f"expected (low, high), got {value!r}") from exc
    if not low <= lo <= hi:
        raise ConfigError(name, f"need {low} <= low <= high, got ({lo}, {hi})")
    return lo, hi


@dataclass(frozen=True)
class EnvArgs:
    """The validated arguments both envs take (their docstrings' Arguments section)."""

    params: CraneParams
    payload_mass_range: tuple[float, float]
    target_distance_range: tuple[float, float]
    limits: ActionLimits
    reward_weights: RewardWeights
    success: SuccessCriteria
    start: StartDistribution
    cost_margin: float  #: [rad]
    terminate_on_wheel_lift: bool
    frame_skip: int

    @property
    def dt(self) -> float:
        """Control step [s]."""
        return self.frame_skip * PHYSICS_DT

    @classmethod
    def parse(
        cls,
        pendulum: str = "single",
        payload_mass_range: tuple[float, float] = (0.5, 2.5),
        target_distance_range: tuple[float, float] = (3.0, 8.0),
        crane: CraneParams | str | Path | None = None,
        frame_skip: int = 10,
        limits: ActionLimits | dict | None = None,
        reward_weights: RewardWeights | dict | None = None,
        success: SuccessCriteria | dict | None = None,
        start_luff_range: tuple[float, float] = (math.radians(10.0), math.radians(60.0)),
        start_margin_deg: float = 2.0,
        start_reserve_n: float = 0.0,
        cost_margin_deg: float = 1.0,
        terminate_on_wheel_lift: bool = False,
    ) -> EnvArgs:
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, int) or frame_skip < 1:
            raise UserError(f"frame_skip: expected a positive integer, got {frame_skip!r}")
        params = crane if isinstance(crane, CraneParams) else CraneParams.from_yaml(crane) if crane else CraneParams()
        mass_range = value_range(payload_mass_range, "payload_mass_range", 1e-3)
        params.check_payload_mass(mass_range[1], "payload_mass_range")
        lim: ActionLimits = typed(ActionLimits, limits, "limits")
        luff_range = value_range(start_luff_range, "start_luff_range", lim.luff_min)
        if luff_range[1] > lim.luff_max:
            raise ConfigError("start_luff_range", f"must lie within the luff range, up to {lim.luff_max} rad")
        reserve = as_float(start_reserve_n, "start_reserve_n")
        if reserve < 0.0:
            raise ConfigError("start_reserve_n", f"must not be negative, got {reserve}")
        start = StartDistribution(
            mass_range, luff_range, math.radians(as_float(start_margin_deg, "start_margin_deg")), reserve
        )
        return cls(
            params=params.replace(pendulum=pendulum),
            payload_mass_range=mass_range,
            target_distance_range=value_range(target_distance_range, "target_distance_range", 0.0),
            limits=lim,
            reward_weights=typed(RewardWeights, reward_weights, "reward_weights"),
            success=typed(SuccessCriteria, success, "success"),
            start=start,
            cost_margin=math.radians(as_float(cost_margin_deg, "cost_margin_deg")),
            terminate_on_wheel_lift=bool(terminate_on_wheel_lift),
            frame_skip=frame_skip,
        )


def check_action(action: Any) -> np.ndarray:
    """One env's action as float64 (4,); ValueError on a wrong shape or a non-finite value."""
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (4,):
        raise UserError(f"action: expected shape (4,), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise UserError(f"action: must be finite, got {a.tolist()}")
    return a


def observation_names(is_double: bool) -> tuple[str, ...]:
    """Names of the observation entries, in order (the envs' docstring table)."""
    segment2 = ("phi2", "theta2", "phi2_rate", "theta2_rate") if is_double else ()
    return (
        *("speed", "steering", "yaw_rate", "sin_slew", "cos_slew", "slew_rate", "luff", "luff_rate"),
        *("phi", "theta", "phi_rate", "theta_rate", *segment2),
        *("target_x", "target_y", "payload_vx", "payload_vy", "payload_mass", "margin"),
    )


def encode_observation(
    limits: ActionLimits,
    drive: tuple[Any, ...],
    swing: tuple[Any, ...],
    to_target: tuple[Any, Any],
    payload_velocity: tuple[Any, Any],
    mass_fraction: Any,
    margin: Any,
    xp: Any = math,
) -> np.ndarray:
    """The observation (the envs' docstring table) from the driven state
    ``drive`` = (v, gamma, psi, psi', beta, beta', alpha, alpha'), the swing angles and
    rates, the payload-to-target vector and the payload velocity (world x, y), the
    payload mass over the range's top and the margin; floats (``xp=math``: shape (n,))
    or arrays of N episodes (``xp=numpy``: shape (N, n)). float32, clipped to OBS_BOUND."""
    v, gamma, psi, psi_dot, beta, beta_dot, alpha, alpha_dot = drive
    c, s = xp.cos(psi), xp.sin(psi)
    (dx, dy), (vx, vy) = to_target, payload_velocity
    values = (
        v / limits.speed_max,
        gamma / limits.steer_max,
        psi_dot,
        xp.sin(beta),
        xp.cos(beta),
        beta_dot / limits.slew_rate_max,
        alpha,
        alpha_dot / limits.luff_rate_max,
        *swing,
        (c * dx + s * dy) / TARGET_SCALE,
        (-s * dx + c * dy) / TARGET_SCALE,
        (c * vx + s * vy) / PAYLOAD_VELOCITY_SCALE,
        (-s * vx + c * vy) / PAYLOAD_VELOCITY_SCALE,
        mass_fraction,
        margin,
    )
    out = np.array(values, dtype=np.float32) if xp is math else np.stack(values, axis=-1).astype(np.float32)
    return np.clip(out, -OBS_BOUND, OBS_BOUND)
