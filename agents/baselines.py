"""Classical baselines: a planned point-and-drive manoeuvre, raw (bang-coast-bang) or
input-shaped (ZV), with a swing-damping settle phase at the target.

The base motion of the crane is kinematic (doc s. 5, [5.1]), so a manoeuvre planned at
rest from the first observation is executed exactly; only the payload swings. Where
something else changes the actions (the stability shield), the baseline notices the
departure from the plan's rates, brakes to rest and plans again (``replan``, on by
default; the residual agents' baseline runs open loop, as they were trained). The plan:

1. *Turn* (when the target is off the cart's axis): at rest, steer to the limit; drive
   the arc about the turning centre C = (-l_c/2, +-l_c/tan(gamma_max)) until the target
   lies on the cart's x axis (closed form in :meth:`PointAndDrive._turn`, two solutions:
   target ahead or behind); at rest, steer back. A target inside the turning circle is
   first cleared by a straight move.
2. *Drive*: straight, the distance that leaves the target at the payload radius
   R = l_a2 + l_b cos(alpha) from the slew axis, while the boom slews to point at it
   (boom forward or back: two solutions). Each move is the time-optimal bang-coast-bang
   velocity profile (full acceleration, coast at the speed limit if reached, full
   deceleration): :func:`profile`.
3. *Settle*: feedback that damps the swing and servos the payload onto the target: the
   boom tip is accelerated by u = c l (phi', theta') + k_p e_tip - k_v v_tip, through the
   base (cart x) and the slew and luff (cart y).

Of the (up to) four plans, the shortest whose final pose keeps a static holding-load
reserve of ``final_reserve_n`` is executed (else the most stable): a crane operator's
load chart, in the shield's terms.

:class:`ZeroVibration` convolves every planned acceleration with a ZV shaper
(impulses 1/2, 1/2 half a period apart) or, ``zvd``, a ZVD shaper (1/4, 1/2, 1/4, a
period in all: zero residual swing and zero sensitivity to the mode's frequency, so a
cable longer than planned leaves little swing) per pendulum mode: omega = sqrt(g/l)
for the single pendulum, both modes of [4.1]-[4.2] for the double (the shapers
convolved).
The standard anti-sway practice: the same moves end with (nearly) no residual swing,
at the price of half a period per shaped mode. ``zv-half`` is ZV at half of every
acceleration and speed limit, the limits at which the stability shield's gentler
backup brakes (``wrappers/shield.py``): a move the shield can always brake the same way,
and a smaller swing (a / g = 0.2 rad while accelerating at full limits), so the shield
has to intervene less.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields

import numpy as np

from crane_gym.configio import ConfigError, as_float
from crane_gym.envs.common import PAYLOAD_VELOCITY_SCALE, TARGET_SCALE
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.stability import StabilityModel
from crane_gym.stability.swing import double_pendulum_modes

BASELINES = ("bang-coast-bang", "zv", "zv-half", "zvd")
#: Input shapers per undamped mode: impulse amplitudes at multiples of half a period.
SHAPERS = {"zv": (0.5, 0.5), "zvd": (0.25, 0.5, 0.25)}


@dataclass(frozen=True)
class BaselineGains:
    """Speeds and gains of the baselines (fractions are of the action limits)."""

    accel_scale: float = 1.0  #: every planned acceleration and speed, fraction of its limit
    drive_accel: float = 1.0  #: straight moves, fraction of the base acceleration limit
    turn_accel: float = 0.5  #: arcs, fraction of the base acceleration limit
    turn_speed: float = 1.5  #: arcs, speed limit [m/s]
    clearance: float = 0.3  #: target kept this far outside the turning circle [m]
    lateral_ok: float = 0.5  #: no turn while |target y| <= lateral_ok * R (the slew reaches it)
    damping: float = 3.0  #: c, swing-rate gain [1/s] (2 zeta omega, zeta ~ 0.5)
    k_p: float = 1.0  #: tip position gain [1/s^2]
    k_v: float = 2.0  #: tip velocity gain [1/s]
    final_reserve_n: float = 60.0  #: preferred least holding-load reserve of the final pose [N]
    #: largest departure of the observed rates (speed, steering, slew and luff rates, each
    #: over its limit) from the plan's before the baseline brakes to rest and plans anew
    replan_tolerance: float = 0.15

    def __post_init__(self) -> None:
        for f in fields(self):
            value = as_float(getattr(self, f.name), f"gains.{f.name}")
            if value < 0.0 or (value == 0.0 and f.name not in ("clearance", "final_reserve_n")):
                raise ConfigError(f"gains.{f.name}", f"must be positive, got {value}")
            object.__setattr__(self, f.name, value)
        if self.accel_scale > 1.0 or self.drive_accel > 1.0 or self.turn_accel > 1.0:
            raise ConfigError("gains", "accel_scale, drive_accel and turn_accel are fractions of the limits (<= 1)")


def shaper(omegas: list[float], kind: str = "zv") -> tuple[np.ndarray, np.ndarray]:
    """Impulse times [s] and amplitudes of the shapers of undamped modes ``omegas``
    [rad/s], convolved (Singer and Seering 1990): per mode, ZV (1/2, 1/2) at
    (0, pi / omega); ZVD (1/4, 1/2, 1/4) at (0, pi / omega, 2 pi / omega), whose residual
    vibration also has zero slope in omega, so it tolerates a frequency error."""
    if kind not in SHAPERS:
        raise UserError(f"shaper: expected one of {', '.join(SHAPERS)}, got {kind!r}")
    times, amps = np.zeros(1), np.ones(1)
    for w in omegas:
        times = np.concatenate([times + k * math.pi / w for k in range(len(SHAPERS[kind]))])
        amps = np.concatenate([amps * a for a in SHAPERS[kind]])
    return times, amps


def bcb_velocity(distance: float, accel: float, v_max: float) -> tuple[float, float, float]:
    """Bang-coast-bang profile covering ``distance`` (signed): peak speed (signed),
    acceleration time, coast time."""
    d = abs(distance)
    v_c = min(v_max, math.sqrt(accel * d))
    t_a = v_c / accel if v_c > 0 else 0.0
    t_c = d / v_c - t_a if v_c > 0 else 0.0
    return math.copysign(v_c, distance), t_a, max(t_c, 0.0)


def profile(distance: float, accel: float, v_max: float, dt: float, times: np.ndarray, amps: np.ndarray) -> np.ndarray:
    """Per-control-step accelerations of the bang-coast-bang move over ``distance``,
    shaped by the impulses (``times``, ``amps``): a_k = (v((k+1) dt) - v(k dt)) / dt of
    the shaped velocity v(t) = sum_i A_i v_bcb(t - t_i)."""
    v_c, t_a, t_c = bcb_velocity(distance, accel, v_max)
    if v_c == 0.0:
        return np.zeros(0)
    total = 2 * t_a + t_c + float(times[-1])
    t = np.arange(math.ceil(total / dt - 1e-9) + 1) * dt

    def v_bcb(s: np.ndarray) -> np.ndarray:
        rise = np.clip(s / t_a, 0.0, 1.0)
        fall = np.clip((s - t_a - t_c) / t_a, 0.0, 1.0)
        return v_c * (rise - fall)

    v = sum(a * v_bcb(t - ti) for ti, a in zip(times, amps, strict=True))
    return np.diff(v) / dt


def _ramp(delta: float, rate: float, dt: float) -> np.ndarray:
    """Per-step rates (fractions of ``rate``) that change a quantity by ``delta`` exactly."""
    n = abs(delta) / (rate * dt)
    steps = np.ones(math.ceil(n - 1e-9))
    if len(steps):
        steps[-1] = n - (len(steps) - 1)
    return math.copysign(1.0, delta) * steps


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class PointAndDrive:
    """The planned manoeuvre and the settle phase (module docstring); ``shaped``
    selects input shaping by ``shaping`` (a key of ``SHAPERS``). Call :meth:`reset` at
    each episode start (the plan is made on the first call after it), then call it with
    observations.

    With ``replan``, the plan is followed in closed loop: where the observed rates
    depart from the plan's (integrated from its accelerations) by more than
    ``gains.replan_tolerance`` of their limits (actions that something else changed,
    the stability shield's), the baseline brakes base, slew and luff to rest (at
    ``accel_scale`` of the limits) and plans again from there. Left alone, the plan
    runs exactly (the base motion is kinematic), so this never triggers."""

    def __init__(
        self,
        env,
        shaped: bool = False,
        gains: BaselineGains | None = None,
        shaping: str = "zv",
        plan_crane: CraneParams | None = None,
        replan: bool = True,
    ) -> None:
        base = env.unwrapped
        self.lim, self.dt = base.limits, base.dt
        #: the crane the plan is made for: the env's, or ``plan_crane`` (a controller designed
        #: for a nominal crane that runs on another, e.g. a longer cable)
        self.p = base.params if plan_crane is None else plan_crane.replace(pendulum=base.params.pendulum)
        self.mass_scale = base.payload_mass_range[1]
        self.i = {name: k for k, name in enumerate(base.observation_names)}
        self.shaped = shaped
        self.shaping = shaping
        self.gains = gains or BaselineGains()
        self.model = StabilityModel(self.p)
        self.replan = bool(replan)
        lim = self.lim
        #: per action entry: the rate it drives, in the observation, and its limit
        self._rate_names = ("speed", "steering", "slew_rate", "luff_rate")
        self._rate_limits = np.array([lim.speed_max, lim.steer_max, lim.slew_rate_max, lim.luff_rate_max])
        self._accel_limits = np.array([lim.accel, lim.steer_rate, lim.slew_accel, lim.luff_accel])
        self.reset()

    def reset(self) -> None:
        self.plan: np.ndarray | None = None
        self.k = 0
        self.settling = False  #: whether the last action came from the settle phase
        self.braking = False  #: whether it is braking to rest to plan again (``replan``)
        self.replans = 0  #: plans made after the first this episode
        self._expected = np.zeros(4)  #: the plan's rates now, over their limits

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = {name: float(obs[k]) for name, k in self.i.items()}
        rates = np.array([o[name] for name in self._rate_names])
        if self.replan and self.plan is not None and not self.settling:
            if not self.braking and np.abs(rates - self._expected).max() > self.gains.replan_tolerance:
                self.braking = True
            if self.braking:
                if np.abs(rates[[0, 2, 3]]).max() > 1e-3:
                    return self._brake(rates)
                self.braking, self.plan, self.k = False, None, 0
                self.replans += 1
        if self.plan is None:
            self.plan = self._plan(o)
            self._expected = rates.copy()
        if self.k < len(self.plan):
            self.k += 1
            action = self.plan[self.k - 1]
            self._expected = np.clip(
                self._expected + action * self._accel_limits * self.dt / self._rate_limits, -1.0, 1.0
            )
            return action.astype(np.float32)
        self.settling = True
        return self._settle(o)

    def _brake(self, rates: np.ndarray) -> np.ndarray:
        """Base, slew and luff toward rest at ``accel_scale`` of the limits, each stopping
        within a step where it can; the steering held."""
        stopping = rates * self._rate_limits / (self._accel_limits * self.dt)
        f = self.gains.accel_scale
        action = -np.clip(stopping, -f, f)
        action[1] = 0.0
        return action.astype(np.float32)

    # ----------------------------------------------------------------- planning
    def _omegas(self, o: dict[str, float]) -> list[float]:
        p = self.p
        if not self.shaped:
            return []
        if not p.is_double:
            return [math.sqrt(p.g / p.l)]
        w, _ = double_pendulum_modes(p.l1, p.l2, p.m1, o["payload_mass"] * self.mass_scale, p.g)
        return [float(x) for x in w]

    def _radius(self, alpha: float) -> float:
        return self.p.l_a2 + self.p.l_b * math.cos(alpha)

    def _plan(self, o: dict[str, float]) -> np.ndarray:
        """Candidate manoeuvres (each turn solution x boom forward or back); the
        shortest whose final pose keeps ``final_reserve_n``, else the most stable."""
        p = self.p
        times, amps = shaper(self._omegas(o), self.shaping)
        beta0 = math.atan2(o["sin_slew"], o["cos_slew"])
        gamma0 = o["steering"] * self.lim.steer_max
        radius = self._radius(o["luff"])
        # target in the cart frame (origin: cart centre), from the payload position
        swing, _ = self._offset(o)
        payload = np.array([p.l_a, 0.0]) + radius * np.array([math.cos(beta0), math.sin(beta0)]) + swing
        target = payload + TARGET_SCALE * np.array([o["target_x"], o["target_y"]])
        if abs(target[1]) > self.gains.lateral_ok * radius:
            turns = [self._turn(target, gamma0, times, amps, k) for k in (0, 1)]
        else:
            turns = [([(1, _ramp(-gamma0, self.lim.steer_rate, self.dt))], target)]
        plans, finals = [], []
        for moves, after in turns:
            for sign in (1.0, -1.0):
                plan, beta = self._drive(moves, after, radius, beta0, sign, times, amps)
                plans.append(plan)
                finals.append(beta)
        mass = o["payload_mass"] * self.mass_scale
        model = self.model
        loads = model.holding_loads(model.configuration(np.full(len(finals), o["luff"]), np.array(finals)), mass)
        reserve = np.min(np.array(loads), axis=0)
        ok = reserve >= self.gains.final_reserve_n
        k = min(np.flatnonzero(ok), key=lambda j: len(plans[j])) if ok.any() else int(np.argmax(reserve))
        return plans[k]

    def _drive(
        self, moves: list, target: np.ndarray, radius: float, beta0: float, sign: float, times, amps
    ) -> tuple[np.ndarray, float]:
        """The plan: ``moves``, then the straight drive leaving the target at the payload
        radius with the boom forward (``sign`` +1) or back (-1), the slew from the start."""
        p, lim, dt, scale = self.p, self.lim, self.dt, self.gains.accel_scale
        y = float(np.clip(target[1], -radius, radius))
        reach = math.sqrt(max(radius**2 - y**2, 0.0))
        drive, beta = target[0] - p.l_a - sign * reach, math.atan2(y, sign * reach)
        accel = scale * self.gains.drive_accel * lim.accel
        base = profile(drive, accel, scale * lim.speed_max, dt, times, amps) / lim.accel
        slew = profile(_wrap(beta - beta0), scale * lim.slew_accel, scale * lim.slew_rate_max, dt, times, amps)
        slew = slew / lim.slew_accel
        start = sum(len(m) for _, m in moves)
        plan = np.zeros((max(start + len(base), len(slew)), 4))
        k = 0
        for index, fractions in moves:
            plan[k : k + len(fractions), index] = fractions
            k += len(fractions)
        plan[start : start + len(base), 0] = base
        plan[: len(slew), 2] = slew  # the boom slews from the start, while the cart moves
        return np.clip(plan, -1.0, 1.0), beta

    def _turn(self, target: np.ndarray, gamma0: float, times, amps, solution: int) -> tuple[list, np.ndarray]:
        """The clear and turn moves (turn ``solution`` 0 or 1 of the two that put the
        target on the cart's axis) and the target in the cart frame after them."""
        p, lim, g, dt = self.p, self.lim, self.gains, self.dt
        accel, speed = g.accel_scale * g.turn_accel * lim.accel, g.accel_scale * g.turn_speed
        moves: list[tuple[int, np.ndarray]] = []
        side = math.copysign(1.0, target[1])
        rho_turn = p.l_c / math.tan(lim.steer_max)
        centre = np.array([-p.l_c / 2.0, side * rho_turn])
        q = target - centre
        need = rho_turn + g.clearance
        if math.hypot(*q) < need:  # inside the turning circle: clear it straight first
            shift = min((q[0] - s * math.sqrt(need**2 - q[1] ** 2) for s in (1.0, -1.0)), key=abs)
            moves.append((1, _ramp(-gamma0, lim.steer_rate, dt)))
            moves.append((0, profile(shift, accel, speed, dt, times, amps) / lim.accel))
            target = target - np.array([shift, 0.0])
            q, gamma0 = target - centre, 0.0
        rho, eta = math.hypot(*q), math.atan2(q[1], q[0])
        # lateral after turning by omega about C: C_y + rho sin(eta - omega) = 0
        s = math.asin(float(np.clip(-centre[1] / rho, -1.0, 1.0)))
        omega = _wrap(eta - s) if solution == 0 else _wrap(eta - (math.pi - s))
        arc = omega * side * p.l_c / math.sin(lim.steer_max)  # front-axle path, signed by direction
        moves.append((1, _ramp(side * lim.steer_max - gamma0, lim.steer_rate, dt)))
        moves.append((0, profile(arc, accel, speed, dt, times, amps) / lim.accel))
        moves.append((1, _ramp(-side * lim.steer_max, lim.steer_rate, dt)))
        c, sn = math.cos(-omega), math.sin(-omega)
        return moves, centre + np.array([c * q[0] - sn * q[1], sn * q[0] + c * q[1]])

    # ----------------------------------------------------------------- settle
    def _offset(self, o: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal payload position and velocity relative to the boom tip, cart frame,
        small angles (doc s. 2; the double's lower segment is relative to the upper)."""
        p = self.p
        upper, upper_rate = np.array([o["phi"], o["theta"]]), np.array([o["phi_rate"], o["theta_rate"]])
        if not p.is_double:
            return p.l * upper, p.l * upper_rate
        lower = upper + np.array([o["phi2"], o["theta2"]])
        lower_rate = upper_rate + np.array([o["phi2_rate"], o["theta2_rate"]])
        return p.l1 * upper + p.l2 * lower, p.l1 * upper_rate + p.l2 * lower_rate

    def _settle(self, o: dict[str, float]) -> np.ndarray:
        """The settle law (module docstring, step 3): u = c l (phi', theta') + k_p e_tip -
        k_v v_tip, the swing damped through the upper segment's rates. (Damping the
        payload's offset rate l1 phi1' + l2 (phi1' + phi2') instead destabilizes the double
        pendulum's modes, [4.1]-[4.2]: ``tests/agents/test_agents.py``.)"""
        p, lim, g = self.p, self.lim, self.gains
        offset, offset_rate = self._offset(o)
        error = TARGET_SCALE * np.array([o["target_x"], o["target_y"]])
        v_payload = PAYLOAD_VELOCITY_SCALE * np.array([o["payload_vx"], o["payload_vy"]])
        swing_rate = p.l * np.array([o["phi_rate"], o["theta_rate"]])
        u = g.damping * swing_rate + g.k_p * (error + offset) - g.k_v * (v_payload - offset_rate)
        beta, alpha = math.atan2(o["sin_slew"], o["cos_slew"]), o["luff"]
        radial, tangential = u[1] * math.sin(beta), u[1] * math.cos(beta)
        slew = tangential / max(self._radius(alpha), 0.1) / lim.slew_accel
        luff = -radial / (p.l_b * max(math.sin(alpha), 0.1)) / lim.luff_accel
        steer = -o["steering"] * lim.steer_max / (lim.steer_rate * self.dt)  # hold the wheels straight
        return np.clip(np.array([u[0] / lim.accel, steer, slew, luff]), -1.0, 1.0).astype(np.float32)


class ZeroVibration(PointAndDrive):
    """:class:`PointAndDrive` with every planned acceleration ZV-shaped (``shaping="zvd"``:
    ZVD-shaped, a full period per mode instead of half)."""

    def __init__(
        self,
        env,
        gains: BaselineGains | None = None,
        shaping: str = "zv",
        plan_crane: CraneParams | None = None,
        replan: bool = True,
    ) -> None:
        super().__init__(env, shaped=True, gains=gains, shaping=shaping, plan_crane=plan_crane, replan=replan)


def make_baseline(
    name: str,
    env,
    gains: BaselineGains | None = None,
    plan_crane: CraneParams | None = None,
    replan: bool = True,
) -> PointAndDrive:
    """``bang-coast-bang``, ``zv``, ``zv-half`` (ZV at half the acceleration and speed
    limits: slow enough for the stability shield's backup, see the module docstring) or
    ``zvd`` (ZVD at the full limits: robust to a cable length other than the model's),
    planned for ``plan_crane`` (None: the env's crane); ``replan``: closed loop on the
    plan (:class:`PointAndDrive`)."""
    if name == "bang-coast-bang":
        return PointAndDrive(env, gains=gains, plan_crane=plan_crane, replan=replan)
    if name == "zv":
        return ZeroVibration(env, gains=gains, plan_crane=plan_crane, replan=replan)
    if name == "zv-half":
        half = dataclasses.replace(gains or BaselineGains(), accel_scale=0.5)
        return ZeroVibration(env, gains=half, plan_crane=plan_crane, replan=replan)
    if name == "zvd":
        return ZeroVibration(env, gains=gains, shaping="zvd", plan_crane=plan_crane, replan=replan)
    raise UserError(f"policy: expected one of {', '.join(BASELINES)}, got {name!r}")
