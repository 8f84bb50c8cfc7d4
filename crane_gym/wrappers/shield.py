"""Stability shield: the analytic margin as a predictive safety filter.

For a proposed action the filter predicts the worst force-angle margin the crane can
reach, and substitutes the nearest predicted-safe action when it falls below the
threshold. The prediction, from the current state:

* **D'Alembert forces of the commanded accelerations**: the base's acceleration and
  turning (centripetal terms of speed and yaw rate), slew and luff accelerations and
  rates, as rigid-body kinematics of the driven motion (``sim.drive``), at the rates the
  action reaches by the end of the control step.
* **The swing that the commanded accelerations can excite**: a linear pendulum of the
  total cable length l under a constant tip acceleration a swings about phi_eq = -a_x / g
  (theta_eq = -a_y / g) with amplitude A = sqrt((phi - phi_eq)^2 + (phi' / w)^2),
  w = sqrt(g / l), from its current angle and rate, and stays within phi_eq +- A for as
  long as the acceleration holds. The margin is taken at the four corners
  (phi_eq +- A_phi, theta_eq +- A_theta). Double pendulum: as the model doc (section 5)
  does, the payload line from the boom tip is treated as one pendulum of length l1 + l2
  with the lower segment in line; cable masses get the tip's acceleration.
* **Recoverability**: an action is accepted only if the crane can then also brake: from
  the rates the action leaves, braking toward rest at up to half the acceleration limits
  (base, slew, luff; steering held) must keep the margin too, at the start, middle and end
  of the slew and luff travel the braking takes, with the swing bound grown by the shift
  of the swing's equilibrium, and once stopped, at rest with the swing still ringing. So
  speed that cannot be braked without tipping is refused before it is reached.

The predicted margin of an action is the smallest of these; it is safe when at least
the threshold. Known gap (issue 5 notes): abrupt changes of acceleration unload a light
wheel dynamically, which this quasi-static prediction does not see. Candidate search (only when the proposed action is unsafe): the proposed
action scaled toward zero and a grid of 5^4 actions, evaluated in one numpy call; the
nearest safe one (Euclidean, normalized actions) is executed; if none is, the smallest
of the most stable ones, with ``infeasible`` set.

Which action a learner sees: stable-baselines3 stores the action its policy proposed
(the wrapper sits inside the env), so PPO learns as if its action had been executed
while the shield quietly corrected it; ``info["shield"]["executed"]`` carries the
executed one, for a callback that trains on it instead (issue 6).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from crane_gym.envs.mobile_boom_crane import ActionLimits, MobileBoomCraneEnv
from crane_gym.params import CraneParams
from crane_gym.sim import CraneState
from crane_gym.sim.drive import Drive, boom_point_motion, point_acceleration
from crane_gym.stability import StabilityModel
from crane_gym.stability.geometry import configuration

#: Margin [deg] the filter keeps. Provisional: ``crane-gym shield-calibrate`` (issue 5,
#: not built yet) is to choose it from calibration seeds. Below the environment's
#: ``start_margin_deg`` (2 deg), so every start is predicted safe at rest.
DEFAULT_THRESHOLD_DEG = 1.0
#: When no candidate is predicted safe, candidates this close [deg] to the most stable
#: one count as equally stable, and the smallest action among them is executed.
FALLBACK_TIE_DEG = 0.2
#: Fractions of the braking travel (slew and luff) at which the recovery is checked.
RECOVERY_PATH = (0.0, 0.5, 1.0)
#: Fraction of the acceleration limits used by the recovery (braking) check.
BRAKING = 0.5
_GRID = np.array(list(itertools.product((-1.0, -0.5, 0.0, 0.5, 1.0), repeat=4)))
_SCALES = np.linspace(0.9, 0.0, 10)


@dataclass(frozen=True)
class ShieldReport:
    intervened: bool
    proposed: np.ndarray
    executed: np.ndarray
    correction: float  #: |executed - proposed| (normalized actions)
    predicted_margin_deg: float  #: of the executed action
    infeasible: bool  #: no candidate predicted safe: the most stable one was executed

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _clip(x: Any, lo: float, hi: float) -> Any:
    return np.clip(x, lo, hi) if isinstance(x, np.ndarray) else min(max(x, lo), hi)


def _braking(rate: Any, limit: float, dt: float) -> Any:
    """Deceleration toward rest: at most ``limit``, no more than stops ``rate`` in ``dt``."""
    return -_clip(rate / dt, -limit, limit)


def _sqrt(x: Any) -> Any:
    return np.sqrt(x) if isinstance(x, np.ndarray) else math.sqrt(x)


def _minimum(a: Any, b: Any) -> Any:
    return np.minimum(a, b) if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) else min(a, b)


class SafetyFilter:
    """The shield's logic without an env: ``filter(state, payload_mass, action)``."""

    def __init__(
        self, params: CraneParams, limits: ActionLimits, dt: float, threshold_deg: float = DEFAULT_THRESHOLD_DEG
    ) -> None:
        if not (
            isinstance(threshold_deg, (int, float))
            and not isinstance(threshold_deg, bool)
            and 0.0 <= threshold_deg < 45.0
        ):
            raise ValueError(f"threshold_deg: must be a number in [0, 45) deg, got {threshold_deg!r}")
        self.params, self.limits, self.dt = params, limits, dt
        self.threshold = math.radians(threshold_deg)
        self.model = StabilityModel(params)
        self.scale = np.array([limits.accel, limits.steer_rate, limits.slew_accel, limits.luff_accel])
        self.omega = math.sqrt(params.g / params.l)

    # ------------------------------------------------------------------ prediction
    def _swing_now(self, s: CraneState) -> tuple[float, float, float, float]:
        """Angles and rates of the line from the boom tip to the payload (small angles;
        the double pendulum's lower segment is relative to the upper one)."""
        if not self.params.is_double:
            return s.phi, s.theta, s.phi_dot, s.theta_dot
        k = self.params.l2 / self.params.l
        return s.phi + k * s.phi2, s.theta + k * s.theta2, s.phi_dot + k * s.phi2_dot, s.theta_dot + k * s.theta2_dot

    def _accelerations(self, drive: Drive) -> tuple[tuple, Any]:
        """D'Alembert accelerations of the bodies at the drive's pose (cable masses move
        with the tip) and the swing equilibrium (phi_eq, theta_eq) = -(a_tip_x, a_tip_y) / g."""
        p = self.params
        xp = np if isinstance(drive.alpha, np.ndarray) or isinstance(drive.beta, np.ndarray) else math
        nominal = configuration(p, drive.alpha, drive.beta, xp=xp)
        (vc, ac), (vt, at) = boom_point_motion(drive, p, (p.l_bcom, p.l_b), xp)
        cart = point_acceleration(drive, p.l_c, nominal.positions[0])
        boom = point_acceleration(drive, p.l_c, nominal.positions[1], vc, ac)
        tip = point_acceleration(drive, p.l_c, nominal.tip, vt, at)
        accs = (cart, boom, tip, tip) if p.is_double else (cart, boom, tip)
        return accs, (-tip[0] / p.g, -tip[1] / p.g)

    def _box_margin(self, drive: Drive, mass: float, accs: tuple, eq: tuple[Any, Any], amp: tuple[Any, Any]) -> Any:
        """Smallest margin at the four corners of the swing box eq +- amp, at the drive's pose."""
        xp = np if any(isinstance(v, np.ndarray) for v in (*eq, *amp, drive.alpha, drive.beta)) else math
        worst = None
        for sp, st in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            config = configuration(
                self.params, drive.alpha, drive.beta, eq[0] + sp * amp[0], eq[1] + st * amp[1], xp=xp
            )
            m = self.model.evaluate(config, mass, accs, xp=xp).margin
            worst = m if worst is None else _minimum(worst, m)
        return worst

    def predict(self, s: CraneState, mass: float, action: Any) -> Any:
        """Predicted worst margin [rad] of normalized ``action``: shape (4,) gives a float
        (plain-float arithmetic), (N, 4) an array (one numpy evaluation)."""
        a = np.asarray(action, dtype=float) * self.scale
        cmd = [float(c) for c in a] if a.ndim == 1 else [a[:, k] for k in range(4)]
        lim, dt = self.limits, self.dt
        v1 = _clip(s.v + cmd[0] * dt, -lim.speed_max, lim.speed_max)
        b1 = _clip(s.beta_dot + cmd[2] * dt, -lim.slew_rate_max, lim.slew_rate_max)
        a1 = _clip(s.alpha_dot + cmd[3] * dt, -lim.luff_rate_max, lim.luff_rate_max)
        moving = Drive(v=v1, gamma=s.gamma, beta=s.beta, beta_dot=b1, alpha=s.alpha, alpha_dot=a1)
        moving.v_dot, moving.gamma_dot, moving.beta_ddot, moving.alpha_ddot = cmd
        accs, eq = self._accelerations(moving)
        phi0, theta0, phi_rate, theta_rate = self._swing_now(s)
        amp = (
            _sqrt((phi0 - eq[0]) ** 2 + (phi_rate / self.omega) ** 2),
            _sqrt((theta0 - eq[1]) ** 2 + (theta_rate / self.omega) ** 2),
        )
        worst = self._box_margin(moving, mass, accs, eq, amp)
        # recovery: brake toward rest, checked along the slew and luff travel it takes
        slew_brake, luff_brake = BRAKING * lim.slew_accel, BRAKING * lim.luff_accel
        travel_b = b1 * abs(b1) / (2.0 * slew_brake)
        travel_a = a1 * abs(a1) / (2.0 * luff_brake)
        for f in RECOVERY_PATH:
            alpha = _clip(s.alpha + f * travel_a, lim.luff_min, lim.luff_max)
            brake = Drive(v=v1, gamma=s.gamma, beta=s.beta + f * travel_b, beta_dot=b1, alpha=alpha, alpha_dot=a1)
            brake.v_dot = _braking(v1, BRAKING * lim.accel, dt)
            brake.beta_ddot = _braking(b1, slew_brake, dt)
            brake.alpha_ddot = _braking(a1, luff_brake, dt)
            accs_b, eq_b = self._accelerations(brake)
            # braking may start anywhere in the action's swing box: about the new equilibrium
            # the amplitude is at most the old one plus the shift of the equilibrium
            amp_b = (abs(eq[0] - eq_b[0]) + amp[0], abs(eq[1] - eq_b[1]) + amp[1])
            worst = _minimum(worst, self._box_margin(brake, mass, accs_b, eq_b, amp_b))
        # at rest after braking the swing rings about the vertical with what braking left
        rest = Drive(v=0.0, gamma=s.gamma, beta=brake.beta, alpha=brake.alpha)
        accs_r, _ = self._accelerations(rest)
        amp_r = (amp_b[0] + abs(eq_b[0]), amp_b[1] + abs(eq_b[1]))
        return _minimum(worst, self._box_margin(rest, mass, accs_r, (0.0, 0.0), amp_r))

    # ------------------------------------------------------------------ filtering
    def filter(self, s: CraneState, mass: float, action: Any) -> tuple[np.ndarray, ShieldReport]:
        """The action to execute and a report; a predicted-safe action passes unchanged."""
        proposed = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        margin = self.predict(s, mass, proposed)
        if margin >= self.threshold:
            return proposed, ShieldReport(False, proposed, proposed, 0.0, math.degrees(margin), False)
        candidates = np.vstack([_SCALES[:, None] * proposed, _GRID])
        margins = self.predict(s, mass, candidates)
        distance = np.linalg.norm(candidates - proposed, axis=1)
        safe = margins >= self.threshold
        if safe.any():
            k = int(np.argmin(np.where(safe, distance, np.inf)))
        else:  # the most stable candidates (within FALLBACK_TIE), preferring the least effort
            best = margins >= margins.max() - math.radians(FALLBACK_TIE_DEG)
            k = int(np.argmin(np.where(best, np.linalg.norm(candidates, axis=1), np.inf)))
        executed = candidates[k]
        return executed, ShieldReport(
            True, proposed, executed, float(distance[k]), math.degrees(float(margins[k])), not bool(safe.any())
        )


class StabilityShield(gym.Wrapper):
    """Filter each action of a MobileBoomCrane env through :class:`SafetyFilter`;
    ``info["shield"]`` holds the :class:`ShieldReport` as a dict.

    >>> import gymnasium, crane_gym
    >>> env = StabilityShield(gymnasium.make("MobileBoomCrane-v0"))
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    >>> sorted(info["shield"])[:3]
    ['correction', 'executed', 'infeasible']
    >>> env.close()
    """

    def __init__(self, env: gym.Env, threshold_deg: float = DEFAULT_THRESHOLD_DEG) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not isinstance(base, MobileBoomCraneEnv):
            raise TypeError(f"StabilityShield needs a MobileBoomCraneEnv, got {type(base).__name__}")
        self.shield = SafetyFilter(base.params, base.limits, base.dt, threshold_deg)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected 4 finite values, got {a.tolist()}")
        base = self.env.unwrapped
        executed, report = self.shield.filter(base.state, base.sim.payload_mass, a)
        obs, reward, terminated, truncated, info = self.env.step(executed.astype(np.float32))
        info["shield"] = report.as_dict()
        return obs, reward, terminated, truncated, info
