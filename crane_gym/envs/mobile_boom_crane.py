"""MobileBoomCrane-v0: deliver a swinging payload with a mobile boom crane without tipping it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crane_gym.dynamics import far_wheel_reserves
from crane_gym.envs.common import (
    OBS_BOUND,
    PHYSICS_DT,
    ActionLimits,
    EnvArgs,
    check_action,
    encode_observation,
    observation_names,
)
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.sim import Command, CraneSim, CraneState
from crane_gym.stability import StabilityModel
from crane_gym.tasks import DeliveryTask, RewardWeights, Step, SuccessCriteria, check_options, swing_measures

__all__ = ["ActionLimits", "MobileBoomCraneEnv"]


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
    ``bucking`` (-10 when the cart bucks), ``distance`` (-weight x metres from the
    target per step; weight 0, off, by default; not potential-based), ``reserve``
    (-weight x newtons by which the least support-edge holding-load reserve of the wheel
    loads is below ``reserve_level_n``, 20 N, per step; weight 0, off, by default).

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
    stability shield's buffer, ``DEFAULT_THRESHOLD_N``, starts every episode above it), ``cost_margin_deg`` (1.0),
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
            raise UserError(
                f"render_mode: expected one of {self.metadata['render_modes']} or None, got {render_mode!r}"
            )
        args = EnvArgs.parse(
            pendulum,
            payload_mass_range,
            target_distance_range,
            crane,
            frame_skip,
            limits,
            reward_weights,
            success,
            start_luff_range,
            start_margin_deg,
            start_reserve_n,
            cost_margin_deg,
            terminate_on_wheel_lift,
        )
        self.params, self.limits, self.frame_skip = args.params, args.limits, args.frame_skip
        self.payload_mass_range, self.target_distance_range = args.payload_mass_range, args.target_distance_range
        self.start = args.start
        self.terminate_on_wheel_lift = args.terminate_on_wheel_lift
        self.render_mode, self.width, self.height = render_mode, int(width), int(height)
        self.sim = CraneSim(
            self.params, self.limits.sim_config(PHYSICS_DT), self.payload_mass_range[1], visual=render_mode is not None
        )
        self.dt = args.dt
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}  # an instance copy, not the class's
        self.task = DeliveryTask(
            args.target_distance_range, args.reward_weights, args.success, args.cost_margin, self.dt
        )
        self.model = StabilityModel(self.params)
        self.observation_names: tuple[str, ...] = observation_names(self.params.is_double)
        n = len(self.observation_names)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._scale = self.limits.scale
        self._figure = None
        self._state: CraneState | None = None

    # ------------------------------------------------------------------ gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = check_options(options, scalar=True)
        rng = self.np_random
        mass, alpha, beta, heading = self.start.sample(rng, self.model, options)
        state = self._state = self.sim.reset(alpha, beta, payload_mass=mass, psi=heading)
        self.task.reset(rng, state.payload_position[:2], options.get("target"))
        if self.render_mode is not None:
            self.sim.set_marker(tuple(self.task.target), self.task.success.tolerance)
        margin = self.sim.margin(state).margin
        info = self._info(state, margin, wheel_lift=state.wheel_lift)
        if self.render_mode == "human":
            self.render()
        return self._observe(state, margin), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = check_action(action)
        clipped = np.clip(a, -1.0, 1.0)
        command = Command(*(clipped * self._scale).tolist())
        report = self.sim.step(command, self.frame_skip)
        state = self._state = self.sim.state()
        margin = self.sim.margin(state).margin
        swing, swing_sq = swing_measures(_swing_angles(state, self.params.is_double))
        step = Step(
            payload_xy=state.payload_position[:2],
            payload_speed=math.hypot(*state.payload_velocity),
            swing=swing,
            swing_sq=swing_sq,
            margin=margin,
            bucked=report.bucked,
            wheel_lift=report.wheel_lifted,
            reserve=float(far_wheel_reserves(np.asarray(state.wheel_forces, dtype=float)[:, None]).min()),
        )
        terms, delivered = self.task.evaluate(step, clipped)
        terms = {k: float(v) for k, v in terms.items()}  # plain floats already, but for the effort's numpy scalar
        reward = sum(terms.values())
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

    # ------------------------------------------------------------------ for a safety filter
    def crane_state(self) -> CraneState:
        """The crane's full state after the last ``reset`` or ``step`` (what
        :class:`~crane_gym.wrappers.StabilityShield` predicts from, with ``params``,
        ``limits``, ``dt`` and ``payload_mass``)."""
        if self._state is None:
            raise RuntimeError("crane_state(): call reset() first")
        return self._state

    @property
    def payload_mass(self) -> float:
        """The payload of the current episode [kg]."""
        return self.sim.payload_mass

    # ------------------------------------------------------------------ helpers
    def _observe(self, s: CraneState, margin: float) -> np.ndarray:
        target = self.task.target
        return encode_observation(
            self.limits,
            (s.v, s.gamma, s.psi, s.psi_dot, s.beta, s.beta_dot, s.alpha, s.alpha_dot),
            _swing_angles(s, self.params.is_double, rates=True),
            (target[0] - s.payload_position[0], target[1] - s.payload_position[1]),
            s.payload_velocity[:2],
            self.sim.payload_mass / self.payload_mass_range[1],
            margin,
        )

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


def _swing_angles(s: CraneState, double: bool, rates: bool = False) -> tuple[float, ...]:
    """The swing angles (phi, theta[, phi2, theta2]) or, with ``rates``, the observation's
    (phi, theta, phi', theta'[, phi2, theta2, phi2', theta2'])."""
    if rates:
        first = (s.phi, s.theta, s.phi_dot, s.theta_dot)
        return (*first, s.phi2, s.theta2, s.phi2_dot, s.theta2_dot) if double else first
    return (s.phi, s.theta, s.phi2, s.theta2) if double else (s.phi, s.theta)
