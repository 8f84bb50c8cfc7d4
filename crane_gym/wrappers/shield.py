"""Stability shield: the analytic stability model as a predictive safety filter.

For a proposed action the filter predicts how close the crane comes to tipping if it
executes the action for one control step and then brakes to rest (the *backup*), and
substitutes the nearest predicted-safe action when that is too close. Accepting only
actions after which the backup stays safe is what keeps the crane *recoverable*: speed
that cannot be braked without tipping, or a swing that braking would make dangerous, is
refused before it is reached, and the backup of the last accepted action is always there
to fall back on.

**What "too close" means.** The force-angle measure's holding moment about each support
edge (the numerator of theta_i, ``stability/margin.py``) over the edge's span is the load
the wheels away from that edge carry (``StabilityModel.holding_loads``; checked against
the simulated tyre forces at rest in ``tests/wrappers/test_shield.py``). An action is
safe when its predicted worst *holding-load reserve* is at least ``threshold_n``. The
reserve and not the angle: what the prediction leaves out (the tyre springs' dynamic
response, the bodies' rotational inertia) moves wheel loads by newtons, and the same
newtons are a few degrees of margin with the centre of mass high and many with it low,
so no angle buffer fits all poses (results/shield/README.md). The worst force-angle
margin is reported alongside, in degrees.

The prediction, from the current state, for every candidate action at once:

* **Driven motion** (``_rollout``): the action's accelerations for one step, then base,
  slew and luff decelerating toward rest at ``BRAKING`` of their limits, steering held,
  sampled every ``STRIDE`` control steps until all are at rest and one slow swing period
  longer (the swing left rings on; undamped here). D'Alembert accelerations of cart, boom
  and boom tip from the rigid-body kinematics of ``dynamics.drive``.
* **Kick**: the step's first instant, with the change of commanded acceleration from the
  last physics step amplified by the overshoot of the crane's heave mode on its tyre
  springs, exp(-zeta pi / sqrt(1 - zeta^2)) with zeta = c / (2 sqrt(k M)) for the four
  springs together. Known gap: on three wheels (one lifted) the cart's pitch and roll
  couple, and a step can first move a wheel load the other way; the buffer absorbs this
  (both measured in results/shield/README.md).
* **Swing** (``_swing``): the linearized pendulum, single or double ([4.1]-[4.2], the
  double's two modes rather than the doc's one-line approximation), driven by the tip
  acceleration held over each interval and solved exactly mode by mode from the current
  swing angles and rates (checked against Runge-Kutta in the tests).
* **Cable force**: the cable masses pull along their segments with the tensions of
  ``stability/cable.py`` (centripetal terms from the predicted rates): a swinging payload
  presses hardest as it passes the bottom, which a quasi-static box of swing angles
  misses.
* **Small-swing envelope**: a predicted swing beyond ``SWING_MAX`` is unsafe however
  good the loads look, as the linear pendulum is not trusted there (without it the
  aggressive policy winds the payload up far beyond it).

The buffer covers what remains: ``crane-gym shield-calibrate`` picks the smallest with no
bucking on calibration seeds and checks it on held-out seeds (``results/shield/``).

Candidate search (only when the proposed action is unsafe), each stage one numpy call:
the proposed action and the braking action, each scaled toward zero; if none of these
is safe, also a grid of 3^4 actions. The nearest safe candidate (Euclidean, normalized
actions) is executed; if none is, among the most stable ones (within
``FALLBACK_TIE_N``) the one nearest to braking, with ``infeasible`` set.

Which action a learner sees: stable-baselines3 stores the action its policy proposed
(the wrapper sits inside the env), so PPO learns as if its action had been executed
while the shield quietly corrected it, and may come to lean on the shield;
``info["shield"]["executed"]`` carries the executed one, and the callback
``agents.callbacks.StoreExecutedActions`` stores that instead (its docstring says
why it matters).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass
from typing import Any, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np

from crane_gym.dynamics.drive import Drive, boom_point_motion, point_acceleration
from crane_gym.envs.common import ActionLimits
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.sim import CraneState
from crane_gym.stability import StabilityModel
from crane_gym.stability.cable import double_from_tension, single_from_tension
from crane_gym.stability.geometry import Vec3, body_masses, configuration
from crane_gym.stability.swing import double_pendulum_modes

#: Holding-load reserve [N] the filter keeps (``StabilityModel.holding_loads``): chosen by
#: ``crane-gym shield-calibrate``, the smallest with no bucking on the calibration seeds
#: (results/shield/README.md).
DEFAULT_THRESHOLD_N = 50.0
#: When no candidate is predicted safe, candidates this close [N] to the most stable one
#: count as equally stable, and the one nearest to braking is executed.
FALLBACK_TIE_N = 2.0
#: Reserve [N] charged per rad of predicted swing beyond ``SWING_MAX``.
ENVELOPE_PENALTY = 1000.0
#: Largest swing [rad] of the line from the tip to the payload that the linear pendulum
#: is trusted for.
SWING_MAX = 0.3
#: Control steps between the rollout's samples after the first step.
STRIDE = 2
#: Fraction of the acceleration limits the backup brakes with.
BRAKING = 0.5
_GRID = np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=4)))
_SCALES = np.linspace(0.9, 0.0, 10)


@dataclass(frozen=True)
class ShieldReport:
    intervened: bool
    proposed: np.ndarray
    executed: np.ndarray
    correction: float  #: |executed - proposed| (normalized actions)
    predicted_reserve_n: float  #: worst holding-load reserve of the executed action
    predicted_margin_deg: float  #: worst force-angle margin of the executed action
    infeasible: bool  #: no candidate predicted safe: the most stable one was executed

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class SafetyFilter:
    """The shield's logic without an env: ``filter(state, payload_mass, action)``."""

    def __init__(
        self, params: CraneParams, limits: ActionLimits, dt: float, threshold_n: float = DEFAULT_THRESHOLD_N
    ) -> None:
        if isinstance(threshold_n, bool) or not isinstance(threshold_n, (int, float)) or not 0.0 <= threshold_n < 1e4:
            raise UserError(f"threshold_n: must be a number of newtons in [0, 10000), got {threshold_n!r}")
        self.params, self.limits, self.dt = params, limits, dt
        self.threshold_n = float(threshold_n)
        self.model = StabilityModel(params)
        self.scale = np.array([limits.accel, limits.steer_rate, limits.slew_accel, limits.luff_accel])
        self._modes: dict[float, tuple[np.ndarray, ...]] = {}
        # the tyre springs' step response: heave mode of the whole crane on its 4 springs
        mass = sum(body_masses(params, 0.0))
        zeta = 4.0 * params.damp / (2.0 * math.sqrt(4.0 * params.stiff * mass))
        self.kick_overshoot = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2)) if zeta < 1.0 else 0.0

    # ------------------------------------------------------------------ prediction
    def modes(self, mass: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Linear swing per horizontal direction, q'' = -K q + b a_tip with q the segment
        angles (double: the lower one relative to the upper, [4.1]-[4.2]): natural
        frequencies w (ascending), mode shapes V (columns), V^-1 and each mode's
        equilibrium per unit tip acceleration, (V^-1 b) / w^2. Single: w = sqrt(g / l),
        b = -1 / l."""
        if mass not in self._modes:
            p = self.params
            if p.is_double:
                w, shapes = double_pendulum_modes(p.l1, p.l2, p.m1, mass, p.g)
                b = np.array([-1.0, 1.0]) / p.l1
            else:
                w, shapes, b = np.array([math.sqrt(p.g / p.l)]), np.ones((1, 1)), np.array([-1.0 / p.l])
            inverse = np.linalg.inv(shapes)
            self._modes[mass] = w, shapes, inverse, inverse @ b / w**2
        return self._modes[mass]

    def _rollout(self, s: CraneState, cmd: np.ndarray, ring: float) -> tuple[Drive, np.ndarray]:
        """The driven motion under each action for one control step, then the backup:
        braking toward rest at ``BRAKING`` of the limits, steering held. Row 0: the
        kick, the step's first instant, with the change of acceleration amplified by the
        tyre springs' overshoot (``kick_overshoot``); rows 1..T: the end of the step, then
        every ``STRIDE`` steps until the slowest comes to rest and ``ring`` seconds more;
        axis 1: the actions. Returns the motion and the sample times (T + 1, 1) [s]."""
        lim, dt = self.limits, self.dt
        v1 = np.clip(s.v + cmd[:, 0] * dt, -lim.speed_max, lim.speed_max)
        gamma1 = np.clip(s.gamma + cmd[:, 1] * dt, -lim.steer_max, lim.steer_max)
        b1 = np.clip(s.beta_dot + cmd[:, 2] * dt, -lim.slew_rate_max, lim.slew_rate_max)
        a1 = np.clip(s.alpha_dot + cmd[:, 3] * dt, -lim.luff_rate_max, lim.luff_rate_max)
        brakes = BRAKING * np.array([lim.accel, lim.slew_accel, lim.luff_accel])
        stop = max(float(np.max(np.abs(r) / b)) for r, b in zip((v1, b1, a1), brakes, strict=True))
        # sample times: the kick, then the end of step 1, 1 + STRIDE, ... past rest + ring
        t = dt * np.concatenate(([1], np.arange(1, 2 + math.ceil((stop + ring) / dt) + STRIDE, STRIDE)))[:, None]
        tb = t - dt  # braking time so far

        def braked(rate: np.ndarray, brake: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            """Rate, travel since the end of the first step, and acceleration."""
            left = np.maximum(np.abs(rate) - brake * tb, 0.0)
            run = np.minimum(tb, np.abs(rate) / brake)
            travel = np.sign(rate) * (np.abs(rate) * run - 0.5 * brake * run**2)
            return np.sign(rate) * left, travel, np.where(left > 0.0, -np.sign(rate) * brake, 0.0)

        v, _, v_dot = braked(v1, brakes[0])
        beta_dot, beta_travel, beta_ddot = braked(b1, brakes[1])
        alpha_dot, alpha_travel, alpha_ddot = braked(a1, brakes[2])
        first = t == dt  # the action's own step: its accelerations, the pose at its end
        drive = Drive(
            v=v,
            gamma=gamma1,
            beta=s.beta + 0.5 * (s.beta_dot + b1) * dt + beta_travel,
            beta_dot=beta_dot,
            alpha=np.clip(s.alpha + 0.5 * (s.alpha_dot + a1) * dt + alpha_travel, lim.luff_min, lim.luff_max),
            alpha_dot=alpha_dot,
        )
        drive.v_dot = np.where(first, cmd[:, 0], v_dot)
        drive.gamma_dot = np.where(first, cmd[:, 1], 0.0)
        drive.beta_ddot = np.where(first, cmd[:, 2], beta_ddot)
        drive.alpha_ddot = np.where(first, cmd[:, 3], alpha_ddot)
        before = np.array(s.drive_accelerations)
        kick = before + (1.0 + self.kick_overshoot) * (cmd - before)
        for k, name in enumerate(("v_dot", "gamma_dot", "beta_ddot", "alpha_ddot")):
            getattr(drive, name)[0] = kick[:, k]
        return drive, t

    def _segments_now(self, s: CraneState) -> tuple[np.ndarray, ...]:
        """Current segment angles and rates (phi, theta, phi', theta'), each (segments,)."""
        if self.params.is_double:
            pairs = ((s.phi, s.phi2), (s.theta, s.theta2), (s.phi_dot, s.phi2_dot), (s.theta_dot, s.theta2_dot))
            return tuple(np.array(x) for x in pairs)
        return tuple(np.array([x]) for x in (s.phi, s.theta, s.phi_dot, s.theta_dot))

    def _swing(
        self, s: CraneState, mass: float, t: np.ndarray, a_tip: tuple[np.ndarray, np.ndarray]
    ) -> list[np.ndarray]:
        """Segment angles and rates at the sample times ``t`` (T, 1) under the tip
        acceleration held over each interval up to a sample, solved exactly mode by mode:
        with Y = eta + i eta' / w, c_k = exp(-i w (t_k - t_(k-1))), C_k = exp(-i w t_k) and
        e_k the mode's equilibrium over interval k, Y_k = c_k Y_(k-1) + (1 - c_k) e_k, so
        Y_k = C_k (Y_0 + sum_(j<=k) (1 - c_j) e_j / C_j). Returns, each (segments, T, N):
        phi, theta, phi', theta' (double: phi2, theta2 relative to the upper segment)."""
        w, shapes, inverse, gain = self.modes(mass)
        wt = w[:, None, None] * t[None]  # (modes, T, 1)
        big_c = np.exp(-1j * wt)
        small_c = np.exp(-1j * np.diff(wt, axis=1, prepend=0.0))
        angles, rates = [], []
        phi, theta, phi_dot, theta_dot = self._segments_now(s)
        for q0, q0_dot, acc in ((phi, phi_dot, a_tip[0]), (theta, theta_dot, a_tip[1])):
            y0 = (inverse @ q0 + 1j * (inverse @ q0_dot) / w)[:, None, None]
            y = big_c * (y0 + np.cumsum((1.0 - small_c) * gain[:, None, None] * acc / big_c, axis=1))
            angles.append((shapes @ y.real.reshape(len(w), -1)).reshape(y.shape))
            rates.append((shapes @ (w[:, None, None] * y.imag).reshape(len(w), -1)).reshape(y.shape))
        return [angles[0], angles[1], rates[0], rates[1]]

    def _cable_accelerations(self, mass: float, config: Any, swing: list[np.ndarray], a_tip: Vec3) -> tuple[Vec3, ...]:
        """Cable masses pulled along their segments with the tensions of ``stability/cable.py``
        (centripetal terms from the predicted rates, small angles)."""
        p, g = self.params, self.model.gravity
        phi_dot, theta_dot = swing[2], swing[3]
        tip, *cable = (config.tip, *config.positions[2:])
        if not p.is_double:
            d = tuple((cable[0][i] - tip[i]) / p.l for i in range(3))
            return (single_from_tension(g, a_tip, d, p.l * (phi_dot[0] ** 2 + theta_dot[0] ** 2)),)
        d1 = tuple((cable[0][i] - tip[i]) / p.l1 for i in range(3))
        d2 = tuple((cable[1][i] - cable[0][i]) / p.l2 for i in range(3))
        c1 = p.l1 * (phi_dot[0] ** 2 + theta_dot[0] ** 2)
        c2 = p.l2 * ((phi_dot[0] + phi_dot[1]) ** 2 + (theta_dot[0] + theta_dot[1]) ** 2)
        return double_from_tension(g, a_tip, d1, d2, c1, c2, p.m1, mass)

    def predict(self, s: CraneState, mass: float, action: Any) -> tuple[Any, Any]:
        """Predicted worst holding-load reserve [N] and force-angle margin [rad] of
        normalized ``action`` (module docstring): shape (4,) gives floats, (N, 4) arrays."""
        a = np.asarray(action, dtype=float)
        p = self.params
        drive, t = self._rollout(s, np.atleast_2d(a) * self.scale, 2.0 * math.pi / self.modes(mass)[0][0])
        nominal = configuration(p, drive.alpha, drive.beta, xp=np)
        (vc, ac), (vt, at) = boom_point_motion(drive, p, (p.l_bcom, p.l_b), np)
        cart = point_acceleration(drive, p.l_c, nominal.positions[0], xp=np)
        boom = point_acceleration(drive, p.l_c, nominal.positions[1], vc, ac, np)
        tip = point_acceleration(drive, p.l_c, nominal.tip, vt, at, np)
        shape = np.broadcast_shapes(np.shape(drive.alpha), np.shape(drive.beta), np.shape(tip[0]), np.shape(tip[1]))
        swing = self._swing(s, mass, t[1:], (np.broadcast_to(tip[0], shape)[1:], np.broadcast_to(tip[1], shape)[1:]))
        # the kick row: the swing at the step's start
        swing = [
            np.concatenate([np.broadcast_to(q[:, None, None], (q.size, 1, shape[1])), x], axis=1)
            for q, x in zip(self._segments_now(s), swing, strict=True)
        ]
        phi, theta = swing[0], swing[1]
        segments = (phi[0], theta[0], phi[1], theta[1]) if p.is_double else (phi[0], theta[0])
        config = configuration(p, drive.alpha, drive.beta, *segments, xp=np)
        terms = self.model.axis_terms(config, mass, (cart, boom, *self._cable_accelerations(mass, config, swing, tip)))
        reserve = np.min([num / span for (num, _), span in zip(terms, self.model.spans, strict=True)], axis=(0, 1))
        margin = np.min([np.arctan2(num, den) for num, den in terms], axis=(0, 1))
        # outside the small-swing envelope the linear pendulum is not trusted: unsafe, by how far
        line = np.hypot(phi.sum(axis=0), theta.sum(axis=0)) if p.is_double else np.hypot(phi[0], theta[0])
        excess = np.maximum(line, np.hypot(phi[0], theta[0])).max(axis=0) - SWING_MAX
        reserve = np.where(excess > 0.0, np.minimum(reserve, -ENVELOPE_PENALTY * excess), reserve)
        return (float(reserve[0]), float(margin[0])) if a.ndim == 1 else (reserve, margin)

    # ------------------------------------------------------------------ filtering
    def braking_action(self, s: CraneState) -> np.ndarray:
        """The normalized action that brakes base, slew and luff toward rest at up to
        ``BRAKING`` of their limits, holding the steering (the fallback's aim)."""
        lim, dt = self.limits, self.dt
        rates = np.array([s.v / lim.accel, 0.0, s.beta_dot / lim.slew_accel, s.alpha_dot / lim.luff_accel])
        return -np.clip(rates / dt, -BRAKING, BRAKING)

    def filter(self, s: CraneState, mass: float, action: Any) -> tuple[np.ndarray, ShieldReport]:
        """The action to execute and a report; a predicted-safe action passes unchanged."""
        proposed = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        reserve, margin = self.predict(s, mass, proposed)
        if reserve >= self.threshold_n:
            return proposed, ShieldReport(False, proposed, proposed, 0.0, reserve, math.degrees(margin), False)
        brake = self.braking_action(s)
        candidates = np.vstack([_SCALES[:, None] * proposed, _SCALES[:, None] * brake])
        reserves, margins = self.predict(s, mass, candidates)
        if not (reserves >= self.threshold_n).any():  # second stage: the grid
            more = self.predict(s, mass, _GRID)
            candidates = np.vstack([candidates, _GRID])
            reserves, margins = np.concatenate([reserves, more[0]]), np.concatenate([margins, more[1]])
        distance = np.linalg.norm(candidates - proposed, axis=1)
        safe = reserves >= self.threshold_n
        if safe.any():
            k = int(np.argmin(np.where(safe, distance, np.inf)))
        else:  # among the most stable (within FALLBACK_TIE_N), the one nearest to braking
            best = reserves >= reserves.max() - FALLBACK_TIE_N
            k = int(np.argmin(np.where(best, np.linalg.norm(candidates - brake, axis=1), np.inf)))
        executed = candidates[k]
        return executed, ShieldReport(
            True,
            proposed,
            executed,
            float(distance[k]),
            float(reserves[k]),
            math.degrees(float(margins[k])),
            not bool(safe.any()),
        )


@runtime_checkable
class ShieldableEnv(Protocol):
    """What the shield reads of the env it wraps (``MobileBoomCraneEnv`` provides it):
    the crane, the action scaling and the control period at construction; the state and
    the payload before each step."""

    params: CraneParams
    limits: ActionLimits
    dt: float

    def crane_state(self) -> CraneState: ...

    @property
    def payload_mass(self) -> float: ...


class StabilityShield(gym.Wrapper):
    """Filter each action of a crane env (a :class:`ShieldableEnv`, such as
    ``MobileBoomCrane-v0``) through :class:`SafetyFilter`; ``info["shield"]`` holds the
    :class:`ShieldReport` as a dict.

    >>> import gymnasium, crane_gym
    >>> env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> sorted(info["shield"])[:3]
    ['correction', 'executed', 'infeasible']
    >>> env.close()
    """

    def __init__(self, env: gym.Env, threshold_n: float = DEFAULT_THRESHOLD_N) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not isinstance(base, ShieldableEnv):
            raise TypeError(f"StabilityShield needs a crane env (crane_state, payload_mass), got {type(base).__name__}")
        self.base: ShieldableEnv = base
        self.shield = SafetyFilter(base.params, base.limits, base.dt, threshold_n)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise UserError(f"action: expected 4 finite values, got {a.tolist()}")
        try:
            state = self.base.crane_state()
        except RuntimeError:
            raise RuntimeError("StabilityShield: call reset() before step()") from None
        executed, report = self.shield.filter(state, self.base.payload_mass, a)
        obs, reward, terminated, truncated, info = self.env.step(executed.astype(np.float32))
        info["shield"] = report.as_dict()
        return obs, reward, terminated, truncated, info
