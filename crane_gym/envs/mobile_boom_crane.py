"""MobileBoomCrane-v0: deliver a swinging payload with a mobile boom crane without tipping it."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crane_gym.configio import ConfigError, as_float, reject_unknown
from crane_gym.params import CraneParams
from crane_gym.sim import Command, CraneSim, CraneState, SimConfig
from crane_gym.stability import StabilityModel
from crane_gym.stability.swing import cable_deflection
from crane_gym.tasks import DeliveryTask, RewardWeights, Step, SuccessCriteria

#: Bound of every (scaled) observation entry; values beyond are clipped.
OBS_BOUND = 10.0
#: Reset options a caller may set (the rest is drawn from ``np_random``).
RESET_OPTIONS = ("payload_mass", "alpha", "beta", "heading", "target")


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

    def sim_config(self, dt: float) -> SimConfig:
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


def _typed(cls: type, value: Any, name: str) -> Any:
    """An instance of ``cls`` from itself, a mapping of its fields, or None (defaults)."""
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        reject_unknown(value, [f.name for f in fields(cls)], name)
        return cls(**value)
    raise ConfigError(name, f"expected a {cls.__name__} or a mapping, got {type(value).__name__}")


def _range(value: Any, name: str, low: float) -> tuple[float, float]:
    try:
        lo, hi = (as_float(v, name) for v in value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(name, f"expected (low, high), got {value!r}") from exc
    if not low <= lo <= hi:
        raise ConfigError(name, f"need {low} <= low <= high, got ({lo}, {hi})")
    return lo, hi


class MobileBoomCraneEnv(gym.Env):
    """Deliver a payload hanging from a mobile boom crane to a target, without tipping.

    ## Description
    A cart on four tyre springs carries a slewing, luffing boom with a payload on a 1 m
    cable (single pendulum) or a hook and payload (double pendulum): the lab crane of
    ``shared/docs/crane-model.md``, simulated in PyBullet (``crane_gym.sim``). The agent
    drives and steers the base, slews and luffs the boom to bring the payload over a
    target on the ground and hold it there nearly still. Moving fast swings the payload
    and loads the cart: too much and it pivots about a support edge (bucking), which ends
    the episode. The analytic force-angle tip-over margin is part of the observation.

    ## Action space
    ``Box(-1, 1, (4,), float32)``, scaled by ``limits`` (:class:`ActionLimits`):

    | index | command | unit | at +1 (default) |
    |---|---|---|---|
    | 0 | base (front-axle) acceleration | m/s^2 | 2.0 |
    | 1 | steering rate | rad/s | 0.5 |
    | 2 | slew acceleration | rad/s^2 | 1.0 |
    | 3 | luff acceleration | rad/s^2 | 0.5 |

    Speed (<= 3 m/s), steering (|gamma| <= 0.35 rad), slew rate (<= 1.2 rad/s), luff angle
    (0..80 deg, braking to a stop at the ends) and luff rate (<= 0.6 rad/s) saturate.
    Values outside [-1, 1] are clipped and counted in ``info["action_clipped"]``; NaN or
    inf raise ``ValueError``.

    ## Observation space
    ``Box(-10, 10, (n,), float32)``, entries listed by name in ``observation_names``
    (clipped to +-10; the scaled values stay well inside):

    | name | meaning | unit, scaling |
    |---|---|---|
    | speed | front-axle speed v | / speed_max |
    | steering | steering angle gamma | / steer_max |
    | yaw_rate | heading rate | rad/s |
    | sin_slew, cos_slew | slew angle beta | - |
    | slew_rate | beta' | / slew_rate_max |
    | luff | luff angle alpha | rad |
    | luff_rate | alpha' | / luff_rate_max |
    | phi, theta | swing of the (upper) cable, cart frame (doc s. 2) | rad |
    | phi_rate, theta_rate | their rates | rad/s |
    | phi2, theta2, phi2_rate, theta2_rate | lower segment relative to the upper (double only) | rad, rad/s |
    | target_x, target_y | payload-to-target vector in the cart frame | m / 10 |
    | payload_vx, payload_vy | payload velocity in the cart frame | m/s / 3 |
    | payload_mass | | kg / upper end of payload_mass_range |
    | margin | analytic force-angle margin of the current state (D'Alembert) | rad |

    ## Rewards
    Sum of the terms, each in ``info["reward_<name>"]`` (weights: ``reward_weights``,
    :class:`~crane_gym.tasks.RewardWeights`): ``progress`` (potential-based: metres the
    payload got closer to the target), ``success`` (+10 on delivery), ``time`` (-0.01 per
    step), ``swing`` (-0.1 x squared swing angles), ``effort`` (-0.001 x |action|^2),
    ``bucking`` (-10 when the cart bucks).

    ## Starting state
    Crane at rest on its tyre springs, payload hanging still. Payload mass uniform in
    ``payload_mass_range``; luff uniform in ``start_luff_range``, slew uniform in
    [-pi, pi), both redrawn until the static margin is at least ``start_margin_deg``
    and every support edge's static holding-load reserve (``StabilityModel.holding_loads``,
    the load the wheels away from it carry) at least ``start_reserve_n``;
    heading uniform in [-pi, pi); target at a distance uniform in
    ``target_distance_range`` from the payload, direction uniform. ``reset(options=...)``
    may fix ``payload_mass`` [kg], ``alpha``, ``beta``, ``heading`` [rad] and ``target``
    (world x, y [m]); given poses are used as they are.

    ## Episode end
    Terminated on **bucking** (fewer than three wheels on the ground at any physics
    substep, doc s. 6; ``info["termination_reason"] == "bucking"``) or on **delivery**
    (``"delivered"``: payload within 0.2 m of the target horizontally, slower than
    0.15 m/s, each segment swinging less than 0.05 rad, for 0.5 s; see
    :class:`~crane_gym.tasks.SuccessCriteria`). A single lifted wheel is reported in
    ``info["wheel_lift"]`` and ends the episode only with ``terminate_on_wheel_lift``.
    Truncated by the registered time limit (720 steps, 30 s).

    ## Info
    ``margin_deg``, ``wheel_forces`` (N, w1..w4), ``wheel_lift``, ``is_success``,
    ``distance`` (m), ``payload_mass``, ``action_clipped``, ``reward_<name>``, and a
    Safety-Gymnasium cost: ``cost`` = 1 on bucking or a margin below ``cost_margin_deg``,
    with parts ``cost_bucking``, ``cost_low_margin``, ``cost_wheel_lift``
    (``crane_gym.wrappers.SafetyGymnasiumStepAPI`` returns it as the 6-tuple's cost).

    ## Arguments
    ``pendulum`` ("single" or "double"), ``payload_mass_range`` (kg, default (0.5, 2.5)),
    ``target_distance_range`` (m, (3, 8)), ``render_mode`` ("rgb_array", "human" or None),
    ``crane`` (CraneParams or a YAML path; default the lab crane), ``frame_skip``
    (physics steps of 1/240 s per action, 10: 24 Hz), ``limits``, ``reward_weights``,
    ``success`` (dataclasses or mappings of their fields), ``start_luff_range`` (rad,
    (0.17, 1.05)), ``start_margin_deg`` (2.0), ``start_reserve_n`` (0.0 N: no condition; the
    stability shield's buffer, 50, starts every episode inside its safe set), ``cost_margin_deg`` (1.0),
    ``terminate_on_wheel_lift`` (False), ``width``, ``height`` (render size, 480 x 360).

    ## Version history
    * v0: first release.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 24}

    def __init__(
        self,
        pendulum: str = "single",
        payload_mass_range: tuple[float, float] = (0.5, 2.5),
        target_distance_range: tuple[float, float] = (3.0, 8.0),
        render_mode: str | None = None,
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
        width: int = 480,
        height: int = 360,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, int) or frame_skip < 1:
            raise ValueError(f"frame_skip: expected a positive integer, got {frame_skip!r}")
        params = crane if isinstance(crane, CraneParams) else CraneParams.from_yaml(crane) if crane else CraneParams()
        self.params = params.replace(pendulum=pendulum)
        self.payload_mass_range = _range(payload_mass_range, "payload_mass_range", 1e-3)
        self.target_distance_range = _range(target_distance_range, "target_distance_range", 0.0)
        self.limits: ActionLimits = _typed(ActionLimits, limits, "limits")
        self.start_luff_range = _range(start_luff_range, "start_luff_range", self.limits.luff_min)
        if self.start_luff_range[1] > self.limits.luff_max:
            raise ConfigError("start_luff_range", f"must lie within the luff range, up to {self.limits.luff_max} rad")
        self.start_margin = math.radians(as_float(start_margin_deg, "start_margin_deg"))
        self.start_reserve = as_float(start_reserve_n, "start_reserve_n")
        if self.start_reserve < 0.0:
            raise ConfigError("start_reserve_n", f"must not be negative, got {self.start_reserve}")
        self.terminate_on_wheel_lift = bool(terminate_on_wheel_lift)
        self.render_mode, self.width, self.height = render_mode, int(width), int(height)
        self.frame_skip = frame_skip
        self.sim = CraneSim(
            self.params, self.limits.sim_config(1.0 / 240.0), self.payload_mass_range[1], visual=render_mode is not None
        )
        self.dt = frame_skip * self.sim.config.dt
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}  # an instance copy, not the class's
        self.task = DeliveryTask(
            self.target_distance_range,
            _typed(RewardWeights, reward_weights, "reward_weights"),
            _typed(SuccessCriteria, success, "success"),
            math.radians(as_float(cost_margin_deg, "cost_margin_deg")),
            self.dt,
        )
        self.model = StabilityModel(self.params)
        segment2 = ["phi2", "theta2", "phi2_rate", "theta2_rate"] if self.params.is_double else []
        self.observation_names: tuple[str, ...] = (
            *("speed", "steering", "yaw_rate", "sin_slew", "cos_slew", "slew_rate", "luff", "luff_rate"),
            *("phi", "theta", "phi_rate", "theta_rate", *segment2),
            *("target_x", "target_y", "payload_vx", "payload_vy", "payload_mass", "margin"),
        )
        n = len(self.observation_names)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._scale = np.array(
            [self.limits.accel, self.limits.steer_rate, self.limits.slew_accel, self.limits.luff_accel]
        )
        self._figure = None
        self.state: CraneState | None = None  #: the last state read (a shield filters from it)

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"options: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(RESET_OPTIONS)})")
        rng = self.np_random
        mass = (
            float(options["payload_mass"])
            if "payload_mass" in options
            else float(rng.uniform(*self.payload_mass_range))
        )
        alpha, beta = self._start_pose(rng, mass, options)
        heading = float(options["heading"]) if "heading" in options else float(rng.uniform(-math.pi, math.pi))
        state = self.state = self.sim.reset(alpha, beta, payload_mass=mass, psi=heading)
        self.task.reset(rng, state.payload_position[:2], options.get("target"))
        if self.render_mode is not None:
            self.sim.set_marker(tuple(self.task.target), self.task.success.tolerance)
        margin = self.sim.margin(state).margin
        info = self._info(state, margin, wheel_lift=state.wheel_lift)
        if self.render_mode == "human":
            self.render()
        return self._observe(state, margin), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,):
            raise ValueError(f"action: expected shape (4,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: must be finite, got {a.tolist()}")
        clipped = np.clip(a, -1.0, 1.0)
        command = Command(*(clipped * self._scale).tolist())
        report = self.sim.step(command, self.frame_skip)
        state = self.state = self.sim.state()
        margin = self.sim.margin(state).margin
        swing, swing_sq = _swing(state, self.params.is_double)
        step = Step(
            payload_xy=state.payload_position[:2],
            payload_speed=math.hypot(*state.payload_velocity),
            swing=swing,
            swing_sq=swing_sq,
            margin=margin,
            bucked=report.bucked,
            wheel_lift=report.wheel_lifted,
        )
        terms, delivered = self.task.evaluate(step, clipped)
        reward = float(sum(terms.values()))
        terminated = report.bucked or delivered or (self.terminate_on_wheel_lift and report.wheel_lifted)
        info = self._info(state, margin, wheel_lift=report.wheel_lifted)
        info.update({f"reward_{k}": v for k, v in terms.items()}, **self.task.cost(step))
        info.update(action_clipped=int(np.count_nonzero(clipped != a)), is_success=delivered)
        if terminated:
            info["termination_reason"] = "bucking" if report.bucked else "delivered" if delivered else "wheel_lift"
        if self.render_mode == "human":
            self.render()
        return self._observe(state, margin), reward, terminated, False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        frame = self.sim.render_rgb(self.width, self.height)
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def close(self) -> None:
        if self.sim.client is not None:
            self.sim.close()
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None

    # ------------------------------------------------------------------ helpers
    def _start_pose(self, rng: np.random.Generator, mass: float, options: dict[str, Any]) -> tuple[float, float]:
        """Luff and slew from the options, else drawn until statically stable enough."""
        if "alpha" in options or "beta" in options:
            return float(options.get("alpha", self.start_luff_range[0])), float(options.get("beta", 0.0))
        for _ in range(1000):
            alpha, beta = float(rng.uniform(*self.start_luff_range)), float(rng.uniform(-math.pi, math.pi))
            if self.model.margin_scalar(alpha, beta, mass) >= self.start_margin and (
                self.start_reserve == 0.0 or self._static_reserve(alpha, beta, mass) >= self.start_reserve
            ):
                return alpha, beta
        raise ValueError(
            f"payload_mass_range: no start pose for {mass:.2f} kg meets start_margin_deg and start_reserve_n"
        )

    def _static_reserve(self, alpha: float, beta: float, mass: float) -> float:
        """Least holding-load reserve [N] over the support edges, crane at rest."""
        return float(min(self.model.holding_loads(self.model.configuration(alpha, beta, xp=math), mass)))

    def _observe(self, s: CraneState, margin: float) -> np.ndarray:
        lim = self.limits
        c, sn = math.cos(s.psi), math.sin(s.psi)
        dx, dy = self.task.target[0] - s.payload_position[0], self.task.target[1] - s.payload_position[1]
        vx, vy = s.payload_velocity[0], s.payload_velocity[1]
        segment2 = (s.phi2, s.theta2, s.phi2_dot, s.theta2_dot) if self.params.is_double else ()
        values = (
            s.v / lim.speed_max,
            s.gamma / lim.steer_max,
            s.psi_dot,
            math.sin(s.beta),
            math.cos(s.beta),
            s.beta_dot / lim.slew_rate_max,
            s.alpha,
            s.alpha_dot / lim.luff_rate_max,
            s.phi,
            s.theta,
            s.phi_dot,
            s.theta_dot,
            *segment2,
            (c * dx + sn * dy) / 10.0,
            (-sn * dx + c * dy) / 10.0,
            (c * vx + sn * vy) / 3.0,
            (-sn * vx + c * vy) / 3.0,
            self.sim.payload_mass / self.payload_mass_range[1],
            margin,
        )
        return np.clip(np.array(values, dtype=np.float32), -OBS_BOUND, OBS_BOUND)

    def _info(self, s: CraneState, margin: float, wheel_lift: bool) -> dict[str, Any]:
        return {
            "margin_deg": math.degrees(margin),
            "wheel_forces": np.array(s.wheel_forces),
            "wheel_lift": bool(wheel_lift),
            "is_success": False,
            "distance": self.task.distance(s.payload_position[:2]),
            "payload_mass": self.sim.payload_mass,
            "target": self.task.target.copy(),
        }

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            self._figure, ax = plt.subplots()
            ax.set_axis_off()
            self._image = ax.imshow(frame)
        else:
            self._image.set_data(frame)
        self._figure.canvas.draw_idle()
        plt.pause(1.0 / self.metadata["render_fps"])


def _swing(s: CraneState, double: bool) -> tuple[float, float]:
    """Largest segment deflection from the vertical and the sum of squared swing angles."""
    first = cable_deflection(s.phi, s.theta)
    if not double:
        return first, s.phi**2 + s.theta**2
    second = cable_deflection(s.phi2, s.theta2)
    return max(first, second), s.phi**2 + s.theta**2 + s.phi2**2 + s.theta2**2
