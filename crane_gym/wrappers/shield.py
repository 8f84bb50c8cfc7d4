"""Stability shield: the analytic stability model as a predictive safety filter.

For a proposed action the filter predicts how close the crane comes to tipping if it
executes the action for one control step and then falls back on a *backup* that brakes
it to rest, and substitutes the nearest certified action when that is too close.
Accepting only actions after which some backup stays safe is what keeps the crane
*recoverable*: speed that cannot be braked without tipping, or a swing that braking would
make dangerous, is refused before it is reached, and the certified backup of the last
accepted action is always there to fall back on (gatekeeper-style: it is *replayed*
when no new plan certifies).

**What "too close" means.** The force-angle measure's holding moment about each support
edge (the numerator of theta_i, ``stability/margin.py``) over the edge's span is the load
the wheels away from that edge carry (``StabilityModel.holding_loads``; checked against
the simulated tyre forces at rest in ``tests/wrappers/test_shield.py``). A plan is
certified when its predicted worst *holding-load reserve* stays at or above the level

    L = min(threshold_n, max(FLOOR_N, (1 - recovery_fraction) R_rest)) + E

with R_rest the reserve of the current pose at rest (payload hanging still) and E the
unmodelled excursion below. Far from tipping this is the buffer ``threshold_n``; in a
pose whose reserve at rest is below the buffer (half the env's heavy-payload starts) a
plan may lower the reserve by at most a fraction of that pose's own: a barrier-style
condition under which a crane at rest is never refused (the zero action keeps R_rest
exactly), gentle motion is allowed, and motion that would dig deeper toward tipping is
not. The reserve and not the angle: what the prediction leaves out moves wheel loads by
newtons, and the same newtons are a few degrees of margin with the centre of mass high
and many with it low (results/shield/README.md). The worst force-angle margin is
reported alongside, in degrees. A certified plan also keeps the two barriers below,
the double pendulum's swing cap and the settled reserve (``_barriers``).

What the prediction leaves out, and how the filter covers it:

* **Ringing on the tyre springs.** A step change of the action rings the crane on its
  springs, and changes at every step (a random policy's) pump that ringing far beyond
  one kick, worst on three wheels. So the action may change by at most
  R_rest / (``jerk_n_per_kg`` (m + ``JERK_MASS_KG``)) per step (``jerk_n_per_kg`` a
  setting, by default ``JERK_N_PER_KG``; normalized, largest
  component; at least 0.1), on three wheels (a measured wheel load below ``LIFTED_N``)
  with m + ``JERK_MASS_KG`` taken as at least ``THREE_WHEEL_MASS_KG`` (there the crane
  rocks on its springs whatever the payload: a light payload's full step lifted a second
  wheel), and into the plan's backup by at most ``BACKUP_JERK`` times
  that (and a replay approaches its brake by steps of at most that: on three wheels a
  replay that jumped to the other fraction's brake at once lifted a second wheel, in
  the fast env and in PyBullet): a light payload far from
  tipping moves freely, a heavy one near tipping only smoothly (near the edge it
  creeps); the proposal reached by such steps is a candidate.
* **The double pendulum's whip.** The cone bound (below) takes hook and payload as one
  pendulum, and a double pendulum pumped to a wide swing by steps each certified whips
  the crane over later, braked and standing still. So beyond ``SWING_CAP`` (double: the
  swing to which the linear pendulum is checked) a plan may not make the free swing
  wider than it is now (``swing_room``): its widest free swing over the states sampled
  (``_amplitude``: the modes' sizes added up, a bound on the angle of the line to the
  payload and of the upper segment). Held still, a swing keeps its size: the zero
  action passes.
* **Ratcheting.** The level is a fraction of the current pose's R_rest, so steps each
  within their level could walk a crane below the buffer ever nearer to tipping. So the
  pose where a plan's backup stops the crane must have an R_rest of at least
  min(R_rest now, threshold_n) (less ``SETTLED_SLACK_N``): below the buffer the crane
  moves only toward poses at least as stable at rest, above it it does not stop below
  the buffer; at rest the zero action keeps R_rest and passes.
* **The excursion E**: where the measured reserve (the simulated wheel loads, the
  reduced model's in the fast env) is below the model's for the current state, the
  difference is added to the level, on top of the buffer too (a crane ringing on three
  wheels is farther from tipping in the model than on its springs), and forgotten with
  time constant ``EXCURSION_MEMORY_S``.

The prediction, from a :class:`ShieldState` (one crane or a batch, each with its own
candidates and backups, all in one set of numpy calls):

* **Driven motion** (``_rollout``): the action's accelerations for one step (a push:
  to its switch), then the backup: base, slew and luff decelerating toward rest at a fraction of their limits
  (``backups``, by default a quarter, half and full: ``DEFAULT_BACKUPS``), steering held, sampled every ``STRIDE`` control steps
  until all the crane's plans are at rest and one swing period longer (its payload's
  slowest; the swing left rings on, undamped here). D'Alembert accelerations of cart, boom and boom tip from the
  rigid-body kinematics of ``dynamics.drive``.
* **Kicks**: at the step's first instant and at the switch to the backup, the change of
  commanded acceleration is amplified by the overshoot of the crane's heave mode on its
  tyre springs, exp(-zeta pi / sqrt(1 - zeta^2)) with zeta = c / (2 sqrt(k M)) for the
  four springs together.
* **Swing** (``_swing``): the linearized pendulum, single or double ([4.1]-[4.2], the
  double's two modes, per payload), driven by the tip acceleration held over each
  interval and solved exactly mode by mode from the current swing angles and rates
  (checked against Runge-Kutta in the tests). The cable masses pull along their
  segments with the tensions of ``stability/cable.py`` (centripetal terms from the
  predicted rates).
* **Any swing** (``_cone_reserves``): where the predicted swing exceeds ``SWING_MAX``
  (single 0.6 rad, double 0.3: the linear pendulum is not trusted beyond), the payload's pull is bounded
  instead: a
  pendulum of amplitude A pulls the tip along its cable, inside the cone of half-angle A
  about the vertical, with at most m (3 - 2 cos A) (g + |a_tip|) (m g (3 - 2 cos A) at a
  pivot at rest: the tension at the bottom of a swing of amplitude A), A taken from the
  energy of the linear prediction's largest swing, 1 - cos A = A_lin^2 / 2; the worst
  direction in the cone per support edge is closed form. A light payload swinging wide
  pulls little and is left alone; a heavy one is judged by the bound. (Double pendulum:
  hook and payload together as one pendulum on the upper segment, a bound that leaves
  out the lower segment's whip: hence the double's swing cap above.)

The buffer covers what remains (``crane-gym shield-calibrate`` picks the smallest with no
bucking on calibration seeds and checks it on held-out seeds; how the current one was
chosen: ``results/shield/README.md``).
:class:`VectorStabilityShield` filters the fast vector env the same way, all envs in one
batch.

Filtering, batched over cranes: first each proposal alone (the last action held gives
E, from its first instant only); a certified proposal within the step limit passes
unchanged. Only for the others, the candidates, each under every backup in one batch
(predicted only where the plan keeps the step limit, for the brakes, and everywhere for
a crane with no plan to replay; each over its crane's horizon, its slowest plan's, so
neither the mask nor the crane's batch mates change a prediction): the proposal
scaled by 0.75, 0.5, 0.25, it with each component zeroed, braking at half and at full
limits, the zero action, and the proposal reached from the last action by steps of
0.1, 0.25, 0.5, 1 and the allowed step. The nearest certified candidate (Euclidean,
normalized actions) is executed (in a batch the nearest are predicted first, and the rest
only where none of them certifies: ``SEARCH_FIRST``, the same decisions); if none is certified, the backup of the last
certified plan is *replayed* (``replay``): braking at the fraction whose brake,
sustained (half braking followed by half braking, full by full: a half brake followed
by full braking would tie with full braking at every step, and put braking off), is
now predicted safest, of those within ``FALLBACK_TIE_N`` of it the one nearest the last
action, approached from the last action by steps of at most ``BACKUP_JERK`` times the
step limit (on three wheels ``REPLAY_THREE_WHEEL_JERK`` times: a bigger step there
lifted a second wheel; also when the brakes are now predicted unsafe: where all plans are predicted
alike, the gentler step kicks the crane less than full braking of drive, slew and luff
at once, which lifted a wheel of a crane on three); only when there is no plan
either (the first step, or after an infeasible one) is the most stable candidate
executed (among those within
``FALLBACK_TIE_N`` of it, the one nearest to full braking) with ``infeasible`` set.
Which backup certified the executed plan (the gentlest that does) and when it takes
over (``switch_time_s``: one control step, a push's switch time; 0 for a replay) are
reported, and so is why the proposal was not certified (``refused``: which of the step
checks and the barriers it failed, ``REFUSALS``).

**Pushes: a later switch** (``pushes``, on by default: ``DEFAULT_PUSHES``): a plan need
not switch to its backup after one step. The candidates also include *held pushes*: the
base, the slew or the luff driven alone, either sign, at the largest step whose switch
to half braking keeps ``BACKUP_JERK`` (``_push_candidates``), held for ``PUSH_STEPS``
control steps before the backup brakes (the driven motion held, then braked, in
``_rollout``; the swing solved through both). With a swing left undamped (the
simulation's pendulum does not die out) every one-step plan of a crane standing still is
predicted no better than standing still, and a crane at the buffer with its payload
swinging was held for the rest of its episode; a push held against the swing takes
some of it out, and one toward a stabler pose raises the reserve, and either is
certified only if its whole plan keeps the level and the barriers. A certified push is
the plan the filter replays (gatekeeper-style): while it still holds its action, a step
where nothing new certifies goes on with it (``replay``), and only at its switch does
the replay brake. ``push`` in the report: a push was executed.

**A gentler backup** (``backups``; the default ``DEFAULT_BACKUPS`` brakes at a quarter,
half and full limits; before the quarter brake was made the default, at half and full only:
``UNNAMED_BACKUPS`` of ``experiments/shield.py``): a plan must switch to its backup within
``BACKUP_JERK`` times the step limit, and with a heavy payload near the buffer the step
limit is at its floor (0.1), so a plan that accelerates a moving crane on to half braking
jumps by more than that and is refused (``backup_step``): such a crane may only creep, and
a full-action agent's heavy-payload start was held at its start pose for a whole
episode. Braking at a quarter of the limits is a smaller switch (and a smaller kick on the
springs), over a longer rollout; it is tried first (the gentlest), and the report's
``backup`` names it where it certifies (results/shield/README.md, ``quarter_*``). It is
replayed only where it is predicted to keep the crane on its wheels, or clearly safer
than half braking (``REPLAY_GENTLE_GAP_N``): otherwise a replay brakes at
``REPLAY_MIN_FRACTION`` or harder.

**Recovery** (``recover``, on by default: ``DEFAULT_RECOVER``; results/shield/ is its
stress evaluation): the candidates also include slewing and luffing up
the gradient of R_rest (``RECOVERY_RATES``, ``RECOVERY_STEPS``: a creep, braking the base),
and a crane below the buffer (R_rest < ``threshold_n``) that would be held (braking or
the zero action chosen) executes the first certified of them instead, so that a start
the buffer would freeze moves toward a pose where the proposals certify again
(``recovering`` in the report). Each must pass the same barriers as any candidate.

Which action a learner sees: stable-baselines3 stores the action its policy proposed
(the wrapper sits inside the env), so PPO learns as if its action had been executed
while the shield quietly corrected it, and may come to lean on the shield;
``info["shield"]["executed"]`` carries the executed one, and the callback
``agents.callbacks.StoreExecutedActions`` stores that instead (its docstring says
why it matters).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, NamedTuple, Protocol, runtime_checkable

import gymnasium as gym
import numpy as np

from crane_gym.configio import ConfigError
from crane_gym.dynamics.drive import Drive, boom_point_motion, frame_motion, point_acceleration
from crane_gym.dynamics.model import far_wheel_reserves
from crane_gym.envs.common import ActionLimits
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.sim import CraneState
from crane_gym.stability import StabilityModel
from crane_gym.stability.cable import double_from_tension, single_from_tension
from crane_gym.stability.geometry import Vec3, body_masses, configuration, hanging
from crane_gym.stability.swing import double_pendulum_modes

#: Holding-load reserve [N] the filter keeps far from tipping (``L`` in the module
#: docstring): chosen from development stress runs, not yet by ``crane-gym
#: shield-calibrate`` (results/shield/README.md says how).
DEFAULT_THRESHOLD_N = 20.0
#: The fraction of the current pose's reserve at rest by which a plan may lower the
#: reserve where that is below the buffer (``L`` in the module docstring).
DEFAULT_RECOVERY_FRACTION = 0.2
#: Whether a crane held below the buffer is driven up the gradient of its reserve at rest
#: (``recover``, module docstring).
DEFAULT_RECOVER = True
#: The lowest reserve [N] a plan is ever certified with (below every start pose's: the
#: least reserve at rest over 20,000 default starts is about 3 N).
FLOOR_N = 1.0
#: When no candidate is certified and no plan is left, candidates this close [N] to the
#: most stable one count as equally stable, and the one nearest to braking is executed.
FALLBACK_TIE_N = 2.0
#: Largest swing [rad] of the line from the tip to the payload that the linear pendulum
#: is trusted for, per pendulum; beyond it the cone bound judges (module docstring).
#: The single pendulum's prediction of a swinging crane at rest is within 2 N of the
#: simulated wheel loads up to ``SWING_TESTED`` (tested), where the cone bound is up to
#: tens of newtons below them (at 0.3 rad it held agents standing still with a payload
#: swinging just beyond: results/shield/README.md); the double's stays at 0.3 rad.
SWING_TESTED = 0.6
SWING_MAX: dict[str, float] = {"single": SWING_TESTED, "double": 0.3}
#: Per pendulum, the swing [rad] beyond which a plan may not make the swing wider than it
#: is now (its free swing's amplitude, ``free_swing``; plus ``SWING_SLACK``), None: no
#: such barrier. The double pendulum's cone bound leaves out the lower segment's whip, and
#: a double pendulum pumped to a wide swing tips the crane standing still (module
#: docstring); its cap is the swing to which the linear pendulum is checked.
SWING_CAP: dict[str, float | None] = {"single": None, "double": SWING_TESTED}
SWING_SLACK = 1e-3
#: Below the buffer a plan may not stop the crane in a pose whose reserve at rest is lower
#: than the current pose's by more than this [N] (a ratchet of small steps, each within
#: the level, otherwise creeps toward tipping; module docstring): above the simulator's
#: creep at rest, so that the zero action at rest passes, and small enough that a
#: ratchet by it adds up to little.
SETTLED_SLACK_N = 1e-4
#: Time constant [s] with which the filter forgets an unmodelled excursion of the
#: measured reserve below the model's (module docstring).
EXCURSION_MEMORY_S = 1.0
#: In a pose whose reserve at rest is R, with payload m, the action may change by at most
#: R / (JERK_N_PER_KG (m + JERK_MASS_KG)) per step (the largest component of
#: |a - a_last|, normalized; at least 0.1): a step change rings the crane on its tyre
#: springs, and changes at every step pump that ringing far beyond one kick, the more the
#: heavier the load (module docstring). The default of the filter's ``jerk_n_per_kg``.
JERK_N_PER_KG = 45.0
JERK_MASS_KG = 0.3
#: On three wheels (a measured wheel load below ``LIFTED_N``) the crane rocks on its
#: springs about the other three, whatever the payload: there the step limit takes
#: m + JERK_MASS_KG as at least ``THREE_WHEEL_MASS_KG`` (module docstring). At most
#: 1.5 + JERK_MASS_KG, so that a heavy payload's (>= 1.5 kg) limit is the same.
LIFTED_N = 1.0
THREE_WHEEL_MASS_KG = 1.2
#: The switch to a backup may change the action by this many times the allowed step.
BACKUP_JERK = 3.0
#: On three wheels (a measured wheel load below ``LIFTED_N``) a replay approaches its brake
#: by steps of at most this many times the allowed step, not ``BACKUP_JERK`` times: there a
#: replay's jump of up to three step limits at once (into the full brake, or from one
#: brake to another) lifted a second wheel of a crane predicted to stay clear of the buffer
#: (results/shield/README.md, "a replay on three wheels").
REPLAY_THREE_WHEEL_JERK = 1.0
#: Control steps between the rollout's samples after the first step.
STRIDE = 2
#: The backups a filter may use: name and the fraction of the acceleration limits each
#: brakes with (``backups``, module docstring).
BACKUPS: dict[str, float] = {"brake_quarter": 0.25, "brake_half": 0.5, "brake_full": 1.0}
#: The backups a filter uses by default (``backups``), the gentlest tried first.
DEFAULT_BACKUPS = ("brake_quarter", "brake_half", "brake_full")
#: A replay (nothing certified) brakes at no less than this fraction of the limits, where
#: the filter has such a backup, unless a gentler brake is predicted to keep the crane on
#: its wheels (a reserve of at least ``FLOOR_N``) or to keep ``REPLAY_GENTLE_GAP_N`` more
#: than every harder brake. With every brake predicted to tip, a small lead means little
#: (the model is past a lifted wheel): replaying the quarter brake, predicted a little less
#: unsafe than half braking, let a slewing crane run on into tipping (double pendulum,
#: aggressive, heavy seed 100223) where half braking stops it upright; forced to half
#: braking where the quarter brake was predicted upright, or far less unsafe, a crane
#: driving fast toward its target pitched over (single, seeds 100291 and 100357;
#: results/shield/README.md, "the replay's brake").
REPLAY_MIN_FRACTION = 0.5
#: See ``REPLAY_MIN_FRACTION`` [N] (the gaps tried: results/shield/README.md).
REPLAY_GENTLE_GAP_N = 12.0
_SCALES = (0.75, 0.5, 0.25)
#: With ``recover``: the recovery candidates slew and luff up the gradient of the reserve
#: at rest toward these fractions of the rate limits (braking the base), each reached from
#: the last action by a step of these fractions of the allowed step (a creep: each change
#: of the action kicks the crane on its springs), the gradient taken by central
#: differences of ``RECOVERY_STEP_RAD`` and counted as a full direction from
#: ``RECOVERY_GRADIENT_N_PER_RAD``.
RECOVERY_RATES = (0.5, 0.25)
RECOVERY_STEPS = (1.0, 0.25)
RECOVERY_STEP_RAD = 0.01
RECOVERY_GRADIENT_N_PER_RAD = 10.0
_JERKS = (0.1, 0.25, 0.5, 1.0)  # the proposal reached from the last action by steps of at most these
#: What ``refused`` in the report names, in this order: the checks the proposal itself
#: failed (module docstring). The step checks come first, and a proposal that breaks
#: them under every backup is not predicted, so its barriers are not named: ``step`` (the
#: change from the last action beyond the step limit), ``backup_step`` (the switch to
#: every backup beyond ``BACKUP_JERK`` times it); then the barriers that no backup within
#: the step checks keeps: ``level`` (the reserve), ``swing`` (the swing cap),
#: ``settled`` (the pose where the backup stops); ``combined``: each is kept by some
#: backup, all three by none.
REFUSALS = ("step", "backup_step", "level", "swing", "settled", "combined")
#: Whether the candidates include held pushes (``pushes``, module docstring).
DEFAULT_PUSHES = True
#: With ``pushes``: the switch times [control steps] of the pushes, each driving the base,
#: the slew or the luff alone (either sign) before its backup brakes.
PUSH_STEPS = (5, 9, 13)
#: The search predicts each crane's this many nearest candidates first and the others only
#: where none of those is certified (``SafetyFilter.search_first``, ``_tiered_predict``:
#: the same decisions, fewer plans predicted), in batches of at least
#: ``SEARCH_MIN_CRANES`` cranes (one crane's search costs about as much either way:
#: results/shield/README.md, "a tiered search").
SEARCH_FIRST = 2
SEARCH_MIN_CRANES = 8


def backup_names(backups: Any, field: str = "backups") -> tuple[str, ...]:
    """``backups`` checked (names of ``BACKUPS``, at least one, no repeats) and ordered
    gentlest first; a bad one is a ``ConfigError`` (a ``UserError``) naming ``field``."""
    if isinstance(backups, str) or not isinstance(backups, (list, tuple)) or not backups:
        raise ConfigError(field, f"expected a non-empty list of {', '.join(BACKUPS)}, got {backups!r}")
    for name in backups:
        if not isinstance(name, str) or name not in BACKUPS:
            raise ConfigError(field, f"unknown backup {name!r} (expected {', '.join(BACKUPS)})")
    if len(set(backups)) != len(backups):
        raise ConfigError(field, f"a backup is listed twice: {list(backups)!r}")
    return tuple(sorted(backups, key=BACKUPS.__getitem__))


def check_jerk(value: Any, field: str = "jerk_n_per_kg") -> float:
    """The step limit's constant [N/kg] (``JERK_N_PER_KG``) checked: a number in (0, 1e4);
    a bad one a ``ConfigError`` naming ``field``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < value < 1e4:
        raise ConfigError(field, f"expected newtons per kilogram in (0, 1e4), got {value!r}")
    return float(value)


def _rates(s: Any) -> np.ndarray:
    """The driven rates v, gamma' (0: steering held), beta', alpha' of a CraneState (4,) or
    ShieldState (N, 4), in the action's order."""
    zero = np.zeros_like(np.asarray(s.v, dtype=float))
    return np.stack([np.asarray(x, dtype=float) for x in (s.v, zero, s.beta_dot, s.alpha_dot)], axis=-1)


@dataclass(frozen=True)
class ShieldState:
    """What the filter predicts from, for N cranes (SI, rad; last axis N): the driven
    motion, the driven accelerations of the last physics step, the swing relative to the
    cart frame (section 2; double: the lower segment relative to the upper) and the payload."""

    v: np.ndarray
    gamma: np.ndarray
    beta: np.ndarray
    beta_dot: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    accel: np.ndarray  #: (4, N): v', gamma', beta'', alpha''
    swing: np.ndarray  #: (4, segments, N): phi, theta, phi', theta' per segment
    payload_mass: np.ndarray
    #: (N,) the least load [N] of the wheels off a support edge, measured (the simulated
    #: tyre forces); NaN: not measured
    measured_reserve: np.ndarray
    #: (N,) the least load [N] of the four wheels, measured; NaN: not measured
    measured_least_wheel: np.ndarray

    @classmethod
    def from_crane_state(cls, s: CraneState, payload_mass: float, is_double: bool) -> ShieldState:
        """One crane (N = 1) from the PyBullet env's :class:`CraneState`."""
        if is_double:
            swing = [(s.phi, s.phi2), (s.theta, s.theta2), (s.phi_dot, s.phi2_dot), (s.theta_dot, s.theta2_dot)]
        else:
            swing = [(s.phi,), (s.theta,), (s.phi_dot,), (s.theta_dot,)]
        one = (s.v, s.gamma, s.beta, s.beta_dot, s.alpha, s.alpha_dot)
        forces = np.array(s.wheel_forces, dtype=float)[:, None]
        return cls(
            *(np.array([x], dtype=float) for x in one),
            np.array(s.drive_accelerations, dtype=float)[:, None],
            np.array(swing, dtype=float)[:, :, None],
            np.array([payload_mass], dtype=float),
            far_wheel_reserves(forces).min(axis=0),
            forces.min(axis=0),
        )

    @property
    def n(self) -> int:
        return len(self.v)

    def take(self, idx: np.ndarray) -> ShieldState:
        """The cranes ``idx`` (repeats allowed: one row per candidate plan)."""
        return ShieldState(*(getattr(self, f)[..., idx] for f in self.__dataclass_fields__))


def _within_step(candidates: np.ndarray, hold: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """(N, C): whether each candidate (N, C, 4) is reached from the last action ``hold``
    (N, 4) by a step within ``allowed`` (N,) (largest component, normalized)."""
    return np.abs(candidates - hold[:, None]).max(axis=2) <= allowed[:, None] + 1e-9


def _amplitude(shapes: np.ndarray, sizes: list[np.ndarray]) -> np.ndarray:
    """An upper bound [rad] on the swing of the upper segment and of the lower one
    (its angle to the vertical; single: the cable), so also of the line from the tip to
    the payload between them, were the tip held still from a state whose modes
    (``shapes`` (R, segments, modes)) have the sizes |Y| (``SafetyFilter._swing``;
    ``sizes``: per direction, phi and theta, (..., R, modes)): the modes add up at most
    to sum_m |V_sm| |Y_m| per direction and segment."""
    line = [np.einsum("rm,...rm->...r", np.abs(shapes.sum(axis=1)), y) for y in sizes]
    upper = [np.einsum("rm,...rm->...r", np.abs(shapes[:, 0]), y) for y in sizes]
    return np.maximum(np.hypot(*line), np.hypot(*upper))


def _modal(s: ShieldState, w: np.ndarray, inverse: np.ndarray) -> list[np.ndarray]:
    """The swing of ``s`` in modal form, Y = eta + i eta' / w with eta = V^-1 q (``w``,
    ``inverse``: of :meth:`SafetyFilter.modes`), per direction (phi, theta), each (N, modes)."""
    return [
        np.einsum("rms,sr->rm", inverse, s.swing[k]) + 1j * np.einsum("rms,sr->rm", inverse, s.swing[k + 2]) / w
        for k in range(2)
    ]


def _columns(tree: Any, idx: np.ndarray, rows: int) -> Any:
    """``tree`` (nested tuples of arrays whose last axis is ``rows``, and of constants)
    with only the rows ``idx`` of each array."""
    if isinstance(tree, tuple):
        kind = type(tree)
        parts = [_columns(x, idx, rows) for x in tree]
        return kind(*parts) if hasattr(kind, "_fields") else kind(parts)
    if np.ndim(tree) and np.shape(tree)[-1] == rows:
        return np.asarray(tree)[..., idx]
    return tree


class Prediction(NamedTuple):
    """What :meth:`SafetyFilter._predict_rows` predicts of each plan (each (R,), or
    (N, C, backups) from ``_predict``)."""

    reserve: np.ndarray  #: worst holding-load reserve [N]
    margin: np.ndarray  #: worst force-angle margin [rad]
    first: np.ndarray  #: the reserve at the step's first instant [N]
    swing: np.ndarray  #: widest free swing of the states sampled [rad] (``_amplitude``)
    settled: np.ndarray  #: R_rest of the pose where the backup stops the crane [N]


@dataclass(frozen=True)
class ShieldReport:
    intervened: bool
    proposed: np.ndarray
    executed: np.ndarray
    correction: float  #: |executed - proposed| (normalized actions)
    predicted_reserve_n: float  #: worst holding-load reserve of the executed action (its best backup)
    predicted_margin_deg: float  #: worst force-angle margin of the executed action
    infeasible: bool  #: nothing certified and no plan to replay: the most stable candidate was executed
    backup: str  #: the backup of the executed plan (a name of ``backups``; "" when infeasible)
    #: when that backup takes over: one control step, a push's switch time (a push
    #: replayed: the time left to it), 0 for a replayed backup
    switch_time_s: float
    replay: bool  #: nothing new certified: the last certified plan was executed (a push going on, or its backup)
    level_n: float  #: the reserve the plan had to keep (``L``, module docstring)
    recovering: bool  #: a recovery candidate was executed (``recover``, module docstring)
    push: bool  #: a held push was executed (``pushes``, module docstring)
    #: why the proposal was not certified: ``REFUSALS`` joined by "+" ("" where it passed)
    refused: str

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


class SafetyFilter:
    """The shield's logic without an env: ``filter(state, payload_mass, action)`` for one
    crane, ``filter_batch(states, actions)`` for N at once. It remembers each crane's last
    certified plan (to replay): call :meth:`reset` when an episode starts."""

    def __init__(
        self,
        params: CraneParams,
        limits: ActionLimits,
        dt: float,
        threshold_n: float = DEFAULT_THRESHOLD_N,
        recovery_fraction: float = DEFAULT_RECOVERY_FRACTION,
        recover: bool = DEFAULT_RECOVER,
        pushes: bool = DEFAULT_PUSHES,
        backups: Sequence[str] = DEFAULT_BACKUPS,
        jerk_n_per_kg: float = JERK_N_PER_KG,
    ) -> None:
        for name, flag in (("recover", recover), ("pushes", pushes)):
            if not isinstance(flag, bool):
                raise UserError(f"{name}: must be true or false, got {flag!r}")
        for name, value, high, unit in (
            ("threshold_n", threshold_n, 1e4, "a number of newtons"),
            ("recovery_fraction", recovery_fraction, 1.0, "a fraction"),
        ):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value < high:
                raise UserError(f"{name}: must be {unit} in [0, {high:g}), got {value!r}")
        self.params, self.limits, self.dt = params, limits, dt
        self.threshold_n, self.recovery_fraction = float(threshold_n), float(recovery_fraction)
        self.recover, self.pushes = recover, pushes
        #: the step limit's constant [N/kg] (``step_limit``; default ``JERK_N_PER_KG``)
        self.jerk_n_per_kg = check_jerk(jerk_n_per_kg)
        #: the backups used, gentlest first (the report's ``backup`` names the first that certifies)
        self.backups = backup_names(backups)
        self.fractions = np.array([BACKUPS[b] for b in self.backups])
        self._names = np.array([*self.backups, ""])  # index -1: none
        replayable = self.fractions >= REPLAY_MIN_FRACTION  # a replay's brakes (gentler ones: _search's rule)
        self._replayable = replayable if replayable.any() else np.ones_like(replayable)
        self.model = StabilityModel(params)
        #: how many nearest candidates the search predicts first (``SEARCH_FIRST``); None:
        #: every candidate at once. A matter of speed only: the decisions do not depend on it
        self.search_first: int | None = SEARCH_FIRST
        self.scale = np.array([limits.accel, limits.steer_rate, limits.slew_accel, limits.luff_accel])
        self._plan = np.full(1, -1)  # per crane: index into self.backups of its certified plan, -1: none
        self._held = np.zeros((1, 4))  # per crane: the action its certified plan holds before the switch
        self._left = np.zeros(1, dtype=int)  # per crane: control steps it still holds it (0: switched)
        self._excursion = np.zeros(1)  # per crane: the remembered unmodelled excursion [N]
        # the tyre springs' step response: heave mode of the whole crane on its 4 springs
        mass = sum(body_masses(params, 0.0))
        zeta = 4.0 * params.damp / (2.0 * math.sqrt(4.0 * params.stiff * mass))
        self.kick_overshoot = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2)) if zeta < 1.0 else 0.0

    def reset_size(self, n: int) -> None:
        """Filter ``n`` cranes from now on, with no plans yet."""
        self._plan, self._excursion = np.full(n, -1), np.zeros(n)
        self._held, self._left = np.zeros((n, 4)), np.zeros(n, dtype=int)

    def reset(self, mask: Any = None) -> None:
        """Forget the certified plans (of the cranes where ``mask`` is true)."""
        which = slice(None) if mask is None else np.asarray(mask, dtype=bool)
        self._plan[which], self._excursion[which], self._left[which] = -1, 0.0, 0

    # ------------------------------------------------------------------ prediction
    def modes(self, mass: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Linear swing per horizontal direction, q'' = -K q + b a_tip with q the segment
        angles (double: the lower one relative to the upper, [4.1]-[4.2]), for payloads
        ``mass`` (N,): natural frequencies w (N, modes, ascending), mode shapes V
        (N, segments, modes), V^-1 and each mode's equilibrium per unit tip acceleration,
        (V^-1 b) / w^2 (N, modes). Single: w = sqrt(g / l), b = -1 / l."""
        p = self.params
        mass = np.atleast_1d(np.asarray(mass, dtype=float))
        if p.is_double:
            w, shapes = double_pendulum_modes(p.l1, p.l2, p.m1, mass, p.g)
            b = np.array([-1.0, 1.0]) / p.l1
        else:
            w = np.full((len(mass), 1), math.sqrt(p.g / p.l))
            shapes, b = np.ones((len(mass), 1, 1)), np.array([-1.0 / p.l])
        inverse = np.linalg.inv(shapes)
        return w, shapes, inverse, (inverse @ b) / w**2

    def _first_step(
        self, s: ShieldState, cmd: np.ndarray, braking: np.ndarray, hold: np.ndarray | None = None
    ) -> tuple[np.ndarray, ...]:
        """The rates when the backup takes over, after ``cmd`` (R, 4) (v, gamma, beta',
        alpha') held for ``hold`` (R,) [s] (default: one control step), the backup's
        braking (R, 3) [SI] of base, slew and luff, and the time (R,) [s] from the end of
        the first control step until each row is at rest."""
        lim, dt = self.limits, self.dt
        h = np.full(len(cmd), dt) if hold is None else hold
        v1 = np.clip(s.v + cmd[:, 0] * h, -lim.speed_max, lim.speed_max)
        gamma1 = np.clip(s.gamma + cmd[:, 1] * h, -lim.steer_max, lim.steer_max)
        b1 = np.clip(s.beta_dot + cmd[:, 2] * h, -lim.slew_rate_max, lim.slew_rate_max)
        a1 = np.clip(s.alpha_dot + cmd[:, 3] * h, -lim.luff_rate_max, lim.luff_rate_max)
        brakes = braking[:, None] * np.array([lim.accel, lim.slew_accel, lim.luff_accel])  # (R, 3)
        # a rate that one step of braking stops is stopped over that step (as braking_action does)
        brakes = np.maximum(np.minimum(brakes, np.abs(np.stack([v1, b1, a1], axis=1)) / dt), 1e-9)
        to_rest = h - dt + np.max(np.abs(np.stack([v1, b1, a1], axis=1)) / brakes, axis=1)
        return v1, gamma1, b1, a1, brakes, to_rest

    def _ring(self, s: ShieldState) -> np.ndarray:
        """How long [s] the rollout goes on after a crane is at rest, per row of ``s``:
        the slowest swing period of its payload."""
        mass, inverse = np.unique(s.payload_mass, return_inverse=True)
        return (2.0 * math.pi / self.modes(mass)[0][:, 0])[inverse.reshape(-1)]

    def _rollout(
        self,
        s: ShieldState,
        cmd: np.ndarray,
        braking: np.ndarray,
        ring: Any,
        stop: Any = None,
        hold: np.ndarray | None = None,
        switches: np.ndarray | None = None,
    ) -> tuple[Drive, np.ndarray, np.ndarray]:
        """The driven motion of each row of ``s`` under its action ``cmd`` (R, 4) held for
        ``hold`` (R,) [s] (the switch time; default one control step), then its backup:
        braking toward rest at ``braking`` (R,) of the limits, steering held. Rows 0, 1:
        the kicks at the step's first instant and at the switch to the backup, the change
        of acceleration amplified by the tyre springs' overshoot (``kick_overshoot``);
        rows 2..T: the end of the first step, then every ``STRIDE`` steps (and at the
        switches) until ``stop`` [s] after the first step and ``ring`` [s] more (each a
        number or one per row; ``stop`` by default when the slowest row is at rest: the
        horizon of the crane whose plans these are); each row is sampled at its own switch
        and at those of ``switches`` (R, K) [control steps] (default: every row's).
        A row's samples are its own: where another row's reach further, or fall between
        them, its last sample before is repeated (an interval of zero time, which leaves
        the prediction as it is), so that a crane's plans are predicted alike in any
        batch. Returns the motion (T + 2, R), the sample times (T + 2, R) [s] and, per row,
        the index among rows 2.. of its switch."""
        lim, dt = self.limits, self.dt
        h = np.full(len(cmd), dt) if hold is None else hold
        v1, gamma1, b1, a1, brakes, to_rest = self._first_step(s, cmd, braking, h)
        stop = np.max(to_rest, initial=0.0) if stop is None else stop
        switch = np.rint(h / dt).astype(int)
        shared = np.unique(switch)[None] if switches is None else np.asarray(switches)  # (1 or R, K)
        sampled = np.concatenate([switch[:, None], np.broadcast_to(shared, (len(h), shared.shape[1]))], axis=1)
        # sample times: the two kicks, then the end of step 1, 1 + STRIDE, ... past rest + ring
        ends = np.broadcast_to(2 + np.ceil((stop + ring) / dt).astype(int) + STRIDE, h.shape)  # as arange's end
        strided = np.arange(1, int(ends.max()), STRIDE)
        steps = np.union1d(strided, sampled)
        own = np.isin(steps, strided)[:, None] & (steps[:, None] < ends[None])  # (U, R)
        own[np.searchsorted(steps, sampled).reshape(-1), np.repeat(np.arange(len(h)), sampled.shape[1])] = True
        last = np.maximum.accumulate(np.where(own, np.arange(len(steps))[:, None], 0), axis=0)
        t = np.concatenate([np.full((1, len(h)), dt), h[None], dt * steps[last]])
        tb = np.maximum(t - h, 0.0)  # braking time so far
        held = t <= h + 1e-9  # the action's own steps

        def driven(rate0: np.ndarray, acc: np.ndarray, rate1: np.ndarray, cap: float, brake: np.ndarray) -> tuple:
            """Rate, travel from now (held: the trapezoid rule, exact unless the rate
            saturates) and acceleration; after the switch: braking from ``rate1``."""
            during = np.clip(rate0 + acc * np.minimum(t, h), -cap, cap)
            left = np.maximum(np.abs(rate1) - brake * tb, 0.0)
            run = np.minimum(tb, np.abs(rate1) / brake)
            after = 0.5 * (rate0 + rate1) * h + np.sign(rate1) * (np.abs(rate1) * run - 0.5 * brake * run**2)
            saturated = (np.abs(rate0 + acc * t) > cap) & (t > dt + 1e-9)
            rate = np.where(held, during, np.sign(rate1) * left)
            travel = np.where(held, 0.5 * (rate0 + during) * t, after)
            accel = np.where(held, np.where(saturated, 0.0, acc), np.where(left > 0.0, -np.sign(rate1) * brake, 0.0))
            return rate, travel, accel

        v, _, v_dot = driven(s.v, cmd[:, 0], v1, lim.speed_max, brakes[:, 0])
        beta_dot, beta_travel, beta_ddot = driven(s.beta_dot, cmd[:, 2], b1, lim.slew_rate_max, brakes[:, 1])
        alpha_dot, alpha_travel, alpha_ddot = driven(s.alpha_dot, cmd[:, 3], a1, lim.luff_rate_max, brakes[:, 2])
        gamma = np.where(held, np.clip(s.gamma + cmd[:, 1] * t, -lim.steer_max, lim.steer_max), gamma1)
        # the backup's accelerations at the switch
        backup = np.stack(
            [-np.sign(v1) * brakes[:, 0], np.zeros_like(v1), -np.sign(b1) * brakes[:, 1], -np.sign(a1) * brakes[:, 2]],
            axis=1,
        )
        drive = Drive(
            v=v,
            gamma=gamma,
            beta=s.beta + beta_travel,
            beta_dot=beta_dot,
            alpha=np.clip(s.alpha + alpha_travel, lim.luff_min, lim.luff_max),
            alpha_dot=alpha_dot,
        )
        drive.v_dot, drive.beta_ddot, drive.alpha_ddot = v_dot, beta_ddot, alpha_ddot
        drive.gamma_dot = np.where(held, cmd[:, 1], 0.0)
        before = s.accel.T
        gain = 1.0 + self.kick_overshoot
        kicks = (before + gain * (cmd - before), cmd + gain * (backup - cmd))
        for k, name in enumerate(("v_dot", "gamma_dot", "beta_ddot", "alpha_ddot")):
            for row, kick in enumerate(kicks):
                getattr(drive, name)[row] = kick[:, k]
        return drive, t, np.searchsorted(steps, switch)

    def _swing(
        self, s: ShieldState, t: np.ndarray, a_tip: tuple[np.ndarray, np.ndarray]
    ) -> tuple[list[np.ndarray], np.ndarray]:
        """Segment angles and rates of each row of ``s`` at the sample times ``t`` (T, R)
        or (T, 1) under the tip acceleration (T, R) held over each interval up to a sample, solved
        exactly mode by mode: with Y = eta + i eta' / w, c_k = exp(-i w (t_k - t_(k-1))),
        C_k = exp(-i w t_k) and e_k the mode's equilibrium over interval k,
        Y_k = c_k Y_(k-1) + (1 - c_k) e_k, so Y_k = C_k (Y_0 + sum_(j<=k) (1 - c_j) e_j / C_j).
        Returns, each (segments, T, R): phi, theta, phi', theta' (double: phi2, theta2
        relative to the upper segment); and (R,) the widest free swing (``_amplitude``)
        of the states sampled."""
        w, shapes, inverse, gain = self.modes(s.payload_mass)
        wt = t[:, :, None] * w[None]  # (T, R, modes)
        big_c = np.exp(-1j * wt)
        small_c = np.exp(-1j * np.diff(wt, axis=0, prepend=0.0))
        angles, rates, sizes = [], [], []
        for acc, y0 in zip(a_tip, _modal(s, w, inverse), strict=True):  # phi: the tip's x acceleration, theta: y
            y = big_c * (y0[None] + np.cumsum((1.0 - small_c) * gain[None] * acc[:, :, None] / big_c, axis=0))
            angles.append(np.einsum("rsm,trm->str", shapes, y.real))
            rates.append(np.einsum("rsm,trm->str", shapes, w[None] * y.imag))
            sizes.append(np.abs(y))
        return [angles[0], angles[1], rates[0], rates[1]], _amplitude(shapes, sizes).max(axis=0)

    def _cable_accelerations(self, mass: Any, config: Any, swing: list[np.ndarray], a_tip: Vec3) -> tuple[Vec3, ...]:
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

    def _cone_reserves(
        self, nominal: Any, mass: np.ndarray, bodies: tuple[Vec3, Vec3], a_tip: Vec3, amplitude: np.ndarray
    ) -> np.ndarray:
        """Worst reserve (R,) over the samples when the swung masses pull the tip with at
        most m (3 - 2 cos A) (g + |a_tip|) anywhere in the cone of half-angle A about the
        vertical (module docstring): per support edge (axis a through q), a pull F at the
        tip changes the holding moment by F . ((q - tip) x a), whose least value over the
        cone is -|F| |w| cos(max(0, psi - A)) with psi the angle between the vertical and
        -w, w = (q - tip) x a (and 0 where the whole cone pulls away from the edge)."""
        p, g = self.params, self.model.gravity
        shape = np.shape(nominal.tip[0])
        neutral = tuple(np.broadcast_to(c, shape) for c in g)  # accelerating with gravity: no force
        swung = 2 if p.is_double else 1
        terms = self.model.axis_terms(nominal, mass, (*bodies, *([neutral] * swung)))
        g_norm = math.sqrt(sum(c * c for c in g))
        down = tuple(c / g_norm for c in g)
        pull = mass + p.m1 if p.is_double else mass
        pull = pull * (3.0 - 2.0 * np.cos(amplitude))
        pull = pull * (g_norm + np.sqrt(a_tip[0] ** 2 + a_tip[1] ** 2 + a_tip[2] ** 2))
        tip = nominal.tip
        worst = []
        for (num, _), ((ax, ay, az), (qx, qy, qz)), span in zip(terms, self.model.axes, self.model.spans, strict=True):
            rx, ry, rz = qx - tip[0], qy - tip[1], qz - tip[2]
            wx, wy, wz = ry * az - rz * ay, rz * ax - rx * az, rx * ay - ry * ax
            w_norm = np.sqrt(wx * wx + wy * wy + wz * wz)
            psi = np.arccos(np.clip(-(down[0] * wx + down[1] * wy + down[2] * wz) / np.maximum(w_norm, 1e-12), -1, 1))
            least = -w_norm * np.cos(np.maximum(psi - amplitude, 0.0))
            worst.append((num + np.minimum(0.0, pull * least)) / span)
        return np.min(worst, axis=(0, 1))

    def _predict_rows(
        self,
        s: ShieldState,
        cmd: np.ndarray,
        braking: np.ndarray,
        stop: float | None = None,
        ring: float | None = None,
        hold: np.ndarray | None = None,
        switches: np.ndarray | None = None,
    ) -> Prediction:
        """The :class:`Prediction` of each row of ``s`` under its action ``cmd`` (R, 4) [SI]
        and backup ``braking`` (R,); ``stop``, ``ring``: the rollout's horizon (``_rollout``;
        ``ring`` by default ``_ring``); ``hold`` (R,) [s]: the switch time; ``switches``:
        the other switch times sampled (``_rollout``). ``_predict`` gives each row its
        crane's horizon and switches."""
        p = self.params
        ring = self._ring(s) if ring is None else ring
        drive, t, switch = self._rollout(s, cmd, braking, ring, stop, hold, switches)
        nominal = configuration(p, drive.alpha, drive.beta, xp=np)
        (vc, ac), (vt, at) = boom_point_motion(drive, p, (p.l_bcom, p.l_b), np)
        frame = frame_motion(drive, p.l_c, np)
        cart = point_acceleration(drive, p.l_c, nominal.positions[0], xp=np, frame=frame)
        boom = point_acceleration(drive, p.l_c, nominal.positions[1], vc, ac, np, frame)
        tip = tuple(
            np.broadcast_to(c, drive.v.shape) for c in point_acceleration(drive, p.l_c, nominal.tip, vt, at, np, frame)
        )
        regular, widest_free = self._swing(s, t[2:], (tip[0][2:], tip[1][2:]))
        # the kick rows: the swing at the step's start and at the switch
        cols = np.arange(len(switch))
        swing = [
            np.concatenate([now[:, None], x[:, switch, cols][:, None], x], axis=1)
            for now, x in zip(s.swing, regular, strict=True)
        ]
        phi, theta = swing[0], swing[1]
        segments = (phi[0], theta[0], phi[1], theta[1]) if p.is_double else (phi[0], theta[0])
        config = hanging(p, nominal.positions[1], nominal.tip, *segments, xp=np)  # the nominal pose, swung
        mass = s.payload_mass
        terms = self.model.axis_terms(config, mass, (cart, boom, *self._cable_accelerations(mass, config, swing, tip)))
        reserves = np.min([num / span for (num, _), span in zip(terms, self.model.spans, strict=True)], axis=0)
        reserve, first = reserves.min(axis=0), reserves[0]
        margin = np.min([np.arctan2(num, den) for num, den in terms], axis=(0, 1))
        # beyond the small-swing envelope the linear pendulum is not trusted: the cone bound
        line = np.hypot(phi.sum(axis=0), theta.sum(axis=0)) if p.is_double else np.hypot(phi[0], theta[0])
        widest = np.maximum(line, np.hypot(phi[0], theta[0])).max(axis=0)
        beyond = np.flatnonzero(widest > SWING_MAX[p.pendulum])
        if beyond.size:
            amplitude = np.arccos(np.clip(1.0 - 0.5 * widest[beyond] ** 2, -1.0, 1.0))  # 1 - cos A = A_lin^2 / 2
            rows = _columns((nominal, mass, (cart, boom), tip), beyond, len(mass))
            reserve[beyond] = self._cone_reserves(*rows, amplitude)
        end = configuration(p, drive.alpha[-1], drive.beta[-1], xp=np)  # at rest: the backup's end
        settled = np.min(self.model.holding_loads(end, mass), axis=0)
        return Prediction(reserve, margin, first, widest_free, settled)

    def predict(self, s: CraneState, mass: float, action: Any) -> tuple[Any, Any]:
        """Predicted worst holding-load reserve [N] and force-angle margin [rad] of
        normalized ``action`` under its best backup (module docstring): shape (4,) gives
        floats, (N, 4) arrays."""
        a = np.atleast_2d(np.asarray(action, dtype=float))
        state = ShieldState.from_crane_state(s, mass, self.params.is_double)
        reserve, margin, *_ = (x[0] for x in self._predict(state, a[None]))  # (actions, backups)
        best = np.argmax(reserve, axis=1)
        reserve, margin = reserve[np.arange(len(a)), best], margin[np.arange(len(a)), best]
        return (float(reserve[0]), float(margin[0])) if np.ndim(action) == 1 else (reserve, margin)

    def reserve_at_rest(self, s: ShieldState) -> np.ndarray:
        """R_rest (N,): each crane's least holding-load reserve [N] in its pose at rest,
        the payload hanging still (``StabilityModel.holding_loads``)."""
        config = configuration(self.params, s.alpha, s.beta, xp=np)
        return np.min(self.model.holding_loads(config, s.payload_mass), axis=0)

    def levels(self, s: ShieldState, at_rest: np.ndarray | None = None) -> np.ndarray:
        """The reserve each crane's plan must keep before the excursion, min(buffer,
        max(FLOOR_N, (1 - recovery_fraction) R_rest)) (N,) (module docstring); ``at_rest``:
        R_rest, when already computed."""
        at_rest = self.reserve_at_rest(s) if at_rest is None else at_rest
        return np.minimum(self.threshold_n, np.maximum(FLOOR_N, at_rest * (1.0 - self.recovery_fraction)))

    def free_swing(self, s: ShieldState) -> np.ndarray:
        """(N,) the free swing's amplitude [rad] now (``_amplitude``)."""
        w, shapes, inverse, _ = self.modes(s.payload_mass)
        return _amplitude(shapes, [np.abs(y) for y in _modal(s, w, inverse)])

    def swing_room(self, s: ShieldState) -> np.ndarray:
        """(N,) the widest free swing [rad] a plan may predict: ``SWING_CAP`` of the
        pendulum, or the free swing now (plus ``SWING_SLACK``) where that is wider (inf: no
        cap). Held still, a swing keeps its amplitude: the zero action at rest passes."""
        cap = SWING_CAP[self.params.pendulum]
        if cap is None:
            return np.full(s.n, np.inf)
        return np.maximum(cap, self.free_swing(s) + SWING_SLACK)

    # ------------------------------------------------------------------ filtering
    def braking_action(self, s: CraneState | ShieldState, fraction: Any = BACKUPS["brake_half"]) -> np.ndarray:
        """The normalized action that brakes base, slew and luff toward rest at up to
        ``fraction`` of their limits, holding the steering: (4,) for a CraneState,
        (N, 4) for a ShieldState (``fraction`` a number or one per crane)."""
        f = np.asarray(fraction, dtype=float)[..., None] if np.ndim(fraction) else fraction
        return self._braking(_rates(s), f)

    def _braking(self, rates: Any, fraction: Any) -> np.ndarray:
        """Normalized braking of ``rates`` (v, gamma, beta', alpha' in the last axis; the
        steering entry ignored: held) at up to ``fraction`` of the limits: the action that
        stops each within one step if it can, -clip(rate / (limit dt), -f, f)."""
        stopping = np.asarray(rates, dtype=float) / (self.scale * self.dt)
        stopping[..., 1] = 0.0
        return -np.clip(stopping, -fraction, fraction) + 0.0

    def step_limit(self, s: ShieldState, at_rest: np.ndarray | None = None) -> np.ndarray:
        """(N,) the largest step change of the action (|a - a_last|, normalized, largest
        component) a plan may make: R_rest / (``jerk_n_per_kg`` (m + ``JERK_MASS_KG``)) in
        [0.1, 2], on three wheels m + ``JERK_MASS_KG`` at least ``THREE_WHEEL_MASS_KG``
        (module docstring); ``at_rest``: R_rest, when already computed."""
        at_rest = self.reserve_at_rest(s) if at_rest is None else at_rest
        inertia = s.payload_mass + JERK_MASS_KG
        inertia = np.where(s.measured_least_wheel < LIFTED_N, np.maximum(inertia, THREE_WHEEL_MASS_KG), inertia)
        return np.clip(at_rest / (self.jerk_n_per_kg * inertia), _JERKS[0], 2.0)

    def filter(self, s: CraneState, mass: float, action: Any) -> tuple[np.ndarray, ShieldReport]:
        """The action to execute and a report; a certified action passes unchanged."""
        state = ShieldState.from_crane_state(s, mass, self.params.is_double)
        executed, report = self.filter_batch(state, np.asarray(action, dtype=float)[None])
        return executed[0], ShieldReport(**{k: v[0] if v.ndim > 1 else v[0].item() for k, v in report.items()})

    def filter_batch(self, s: ShieldState, actions: Any) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """:meth:`filter` for N cranes at once: the actions to execute (N, 4) and the
        report's fields, each an array with a leading axis of N. First the proposals alone
        (with the held last action, for the excursion): where one is certified it passes,
        and only the other cranes get the whole candidate search."""
        n = s.n
        if len(self._plan) != n:
            self.reset_size(n)
        proposed = np.clip(np.asarray(actions, dtype=float).reshape(n, 4), -1.0, 1.0)
        hold = np.clip(s.accel.T / self.scale, -1.0, 1.0)  # the last step's accelerations, held
        at_rest = self.reserve_at_rest(s)
        allowed = self.step_limit(s, at_rest)
        smooth = self._smooth(s, proposed[:, None], hold, allowed)  # (N, 1, backups)
        # the proposal's plans where smooth, over the horizon of the proposal's and the held
        # action's, and the held action under the first backup, for its first instant
        mask = np.concatenate([smooth, np.zeros_like(smooth)], axis=1)
        mask[:, 1, 0] = True
        pred = self._predict(s, np.stack([proposed, hold], axis=1), mask)
        reserve, margin = pred.reserve, pred.margin
        # the unmodelled excursion: the model's reserve now (the held accelerations' first
        # instant, which depends on neither backup nor horizon) above the measured one,
        # remembered with EXCURSION_MEMORY_S
        excursion = np.nan_to_num(np.maximum(pred.first[:, 1, 0] - s.measured_reserve, 0.0))
        self._excursion = np.maximum(excursion, self._excursion * math.exp(-self.dt / EXCURSION_MEMORY_S))
        level = self.levels(s, at_rest) + self._excursion
        room, keep = self.swing_room(s), np.minimum(at_rest, self.threshold_n) - SETTLED_SLACK_N
        ok = self._barriers(pred, level, room, keep)[:, 0] & smooth[:, 0]
        passed = ok.any(axis=1)
        refused = self._refusals(pred, level, room, keep, smooth[:, 0], proposed, hold, allowed, passed)
        gentlest = np.argmax(ok, axis=1)
        idx = np.arange(n)
        executed, used = proposed.copy(), np.where(passed, gentlest, -1)
        predicted, predicted_margin = reserve[idx, 0, gentlest], margin[idx, 0, gentlest]
        replay, infeasible, recovering = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool)
        push = np.zeros(n, bool)
        switch, held, left = np.where(passed, self.dt, 0.0), proposed.copy(), np.zeros(n, dtype=int)
        rest = np.flatnonzero(~passed)
        if rest.size:
            found = self._search(
                s.take(rest),
                proposed[rest],
                hold[rest],
                allowed[rest],
                self._plan[rest],
                level[rest],
                room[rest],
                keep[rest],
                at_rest[rest],
                self._held[rest],
                self._left[rest],
            )
            (
                executed[rest],
                used[rest],
                predicted[rest],
                predicted_margin[rest],
                replay[rest],
                infeasible[rest],
                recovering[rest],
                switch[rest],
                push[rest],
                held[rest],
                left[rest],
            ) = found
        self._plan, self._held, self._left = used.copy(), held, left
        correction = np.linalg.norm(executed - proposed, axis=1)
        report = {
            "intervened": correction > 0.0,
            "proposed": proposed,
            "executed": executed,
            "correction": correction,
            "predicted_reserve_n": predicted,
            "predicted_margin_deg": np.degrees(predicted_margin),
            "infeasible": infeasible,
            "backup": self._names[used],
            "switch_time_s": switch,
            "replay": replay,
            "level_n": level,
            "recovering": recovering,
            "push": push,
            "refused": refused,
        }
        return executed, report

    @staticmethod
    def _refusals(
        pred: Prediction,
        level: np.ndarray,
        room: np.ndarray,
        keep: np.ndarray,
        smooth: np.ndarray,
        proposed: np.ndarray,
        hold: np.ndarray,
        allowed: np.ndarray,
        passed: np.ndarray,
    ) -> np.ndarray:
        """(N,) ``refused`` of the report: the ``REFUSALS`` of each crane's proposal
        (``pred`` of the proposal first, ``smooth`` (N, backups) its step checks)."""
        out = np.full(len(passed), "", dtype=f"U{len('+'.join(REFUSALS))}")
        if passed.all():  # the common step: nothing to name (and the string ops are the cost)
            return out
        step = ~passed & ~_within_step(proposed[:, None], hold, allowed)[:, 0]
        predicted = ~passed & ~step & smooth.any(axis=1)
        failed = {
            "step": step,
            "backup_step": ~passed & ~step & ~predicted,
            "level": predicted & ~((pred.reserve[:, 0] >= level[:, None]) & smooth).any(axis=1),
            "swing": predicted & ~((pred.swing[:, 0] <= room[:, None]) & smooth).any(axis=1),
            "settled": predicted & ~((pred.settled[:, 0] >= keep[:, None]) & smooth).any(axis=1),
        }
        failed["combined"] = predicted & ~(failed["level"] | failed["swing"] | failed["settled"])
        for name in REFUSALS:
            out = np.char.add(out, np.where(failed[name], name + "+", ""))
        return np.char.rstrip(out, "+")

    def _predict(
        self,
        s: ShieldState,
        candidates: np.ndarray,
        mask: np.ndarray | None = None,
        holds: np.ndarray | None = None,
        grid: np.ndarray | None = None,
    ) -> Prediction:
        """:meth:`_predict_rows` of each crane's candidates (N, C, 4) under every backup,
        each field (N, C, backups); ``holds`` (N, C) or (C,): each candidate's switch time
        in control steps (default 1). Only the plans where ``mask`` (N, C, backups) is true are
        predicted (the others: reserves -inf, swing +inf), each over its crane's horizon
        (until the slowest of the crane's plans, predicted or not, is at rest, and its
        payload's slowest swing period more), so a plan's prediction depends neither on
        the mask nor on the other cranes of the batch, and sampled at the switch times of
        its crane's plans where ``grid`` (default ``mask``; it must include ``mask``) is
        true: the plans of one ``grid`` are predicted alike in calls with different
        masks."""
        n, c, _ = candidates.shape
        k = len(self.fractions)
        rows = np.repeat(candidates.reshape(-1, 4), k, axis=0) * self.scale
        braking = np.tile(self.fractions, n * c)
        crane = np.repeat(np.arange(n), c * k)
        hold = self.dt * np.repeat(np.broadcast_to(1.0 if holds is None else holds, (n, c)).reshape(-1), k)
        mask = np.ones((n, c, k), bool) if mask is None else np.asarray(mask)
        grid = mask if grid is None else np.asarray(grid)
        # each crane's horizon: until its slowest plan is at rest and its payload's slowest
        # swing period more; its switch times: those of its plans in ``grid``
        to_rest = self._first_step(s.take(crane), rows, braking, hold)[-1].reshape(n, c * k)
        stop = np.repeat(np.max(to_rest, axis=1, initial=0.0), c * k)
        ring = np.repeat(self._ring(s), c * k)
        switch = np.rint(hold / self.dt).astype(int)
        on_grid = grid.reshape(-1)
        times = np.unique(switch[on_grid])
        member = np.zeros((n, len(times)), bool)
        member[crane[on_grid], np.searchsorted(times, switch[on_grid])] = True
        switches = np.where(member[crane], times, switch[:, None])  # (rows, K): a non-member, the row's own
        sel = np.flatnonzero(mask.reshape(-1))
        out = [np.full(n * c * k, np.inf if f == "swing" else -np.inf) for f in Prediction._fields]
        if sel.size:
            part = self._predict_rows(
                s.take(crane[sel]), rows[sel], braking[sel], stop[sel], ring[sel], hold[sel], switches[sel]
            )
            for full, x in zip(out, part, strict=True):
                full[sel] = x
        return Prediction(*(x.reshape(n, c, k) for x in out))

    @staticmethod
    def _barriers(pred: Prediction, level: np.ndarray, room: np.ndarray, keep: np.ndarray) -> np.ndarray:
        """Where a plan (``pred``: (N, C, backups)) keeps each crane's (N,) reserve level,
        swing room (``swing_room``) and settled reserve ``keep`` (the pose where it stops
        may not be less stable at rest than the current one is, or than the buffer)."""
        return (
            (pred.reserve >= level[:, None, None])
            & (pred.swing <= room[:, None, None])
            & (pred.settled >= keep[:, None, None])
        )

    def _smooth(
        self,
        s: ShieldState,
        candidates: np.ndarray,
        hold: np.ndarray,
        allowed: np.ndarray,
        holds: np.ndarray | None = None,
    ) -> np.ndarray:
        """(N, C, backups): whether a plan keeps every step change of the action within
        ``allowed`` (N,): from the last action to the candidate (N, C, 4), and from it to
        its backup's braking action at the switch, after ``holds`` (N, C) or (C,) control steps
        (default 1; so a replayed backup is itself a step within the limit)."""
        lim = self.limits
        rates = _rates(s)[:, None]  # (N, 1, 4)
        caps = np.array([lim.speed_max, np.inf, lim.slew_rate_max, lim.luff_rate_max])
        steps = np.broadcast_to(1.0 if holds is None else np.asarray(holds, dtype=float), candidates.shape[:2])
        after = np.clip(rates + candidates * self.scale * self.dt * steps[..., None], -caps, caps)  # at the switch
        jumps = [np.abs(self._braking(after, f) - candidates).max(axis=2) for f in self.fractions]
        first = _within_step(candidates, hold, allowed)
        to_backup = np.stack(jumps, axis=2) <= BACKUP_JERK * allowed[:, None, None] + 1e-9
        return first[..., None] & to_backup

    def _search(
        self,
        s: ShieldState,
        proposed: np.ndarray,
        hold: np.ndarray,
        allowed: np.ndarray,
        plan: np.ndarray,
        level: np.ndarray,
        room: np.ndarray,
        keep: np.ndarray,
        at_rest: np.ndarray,
        held: np.ndarray,
        left: np.ndarray,
    ) -> tuple[np.ndarray, ...]:
        """The cranes whose proposal is not certified: the nearest certified candidate,
        else the certified plan replayed (its action while it still holds it, ``held``
        for ``left`` more steps, else its backup), else the most stable candidate (module
        docstring); with ``recover``, a crane below the buffer that would be held (braking
        or the zero action chosen) executes a certified recovery candidate instead.
        Returns the executed actions, the backup used (-1: none), its predicted reserve
        and margin, the replay, infeasible and recovering flags, the switch time [s], the
        push flag (a push candidate executed), and the action the executed
        plan holds and the steps it still holds it after this one."""
        n = s.n
        brakes = [self.braking_action(s, np.full(n, f)) for f in self.fractions]
        zeroed = [proposed * (np.arange(4) != j) for j in range(4)]
        reached = [hold + np.clip(proposed - hold, -j, j) for j in (*_JERKS, allowed[:, None])]
        first_brake = 1 + len(_SCALES) + len(zeroed)  # where the brakes are among the candidates
        recovery = self._recovery_candidates(s, hold, allowed) if self.recover else []
        pushes = self._push_candidates(allowed) if self.pushes else []
        listed = [proposed, *(c * proposed for c in _SCALES), *zeroed, *brakes, np.zeros_like(proposed), *reached]
        first_rec = len(listed)
        first_push = first_rec + len(recovery)
        cont = first_push + len(pushes)  # the certified plan's held action, continued (pushes only)
        listed += [*recovery, *(action for action, _ in pushes), *([held] if self.pushes else [])]
        candidates = np.stack(listed, axis=1)
        holds = np.ones(candidates.shape[:2])
        holds[:, first_push:cont] = [steps for _, steps in pushes]
        going = left > 0
        if self.pushes:
            holds[:, cont] = np.maximum(left, 1)
        smooth = self._smooth(s, candidates, hold, allowed, holds)
        # predicted: the plans that may certify, the brakes (replayed) and, for a crane with
        # no plan to replay, every plan (the most stable is executed if none certifies)
        mask = smooth | (plan < 0)[:, None, None]
        mask[:, first_brake : first_brake + len(brakes)] = True
        if self.pushes:
            smooth[:, cont] &= going[:, None]  # only a plan that still holds its action goes on
            mask[:, cont] = going[:, None]
        distance = np.linalg.norm(candidates - proposed[:, None], axis=2)
        recovering_below = np.zeros(candidates.shape[:2], bool)
        recovering_below[:, first_rec:first_push] = (at_rest < self.threshold_n)[:, None]
        pred = self._tiered_predict(s, candidates, holds, mask, smooth, distance, recovering_below, level, room, keep)
        reserve, margin = pred.reserve, pred.margin
        # each candidate's backup: the gentlest that certifies it, else the most stable
        ok = self._barriers(pred, level, room, keep) & smooth
        backup = np.where(ok.any(axis=2), np.argmax(ok, axis=2), np.argmax(reserve, axis=2))
        best = np.take_along_axis(reserve, backup[..., None], axis=2)[..., 0]
        best_margin = np.take_along_axis(margin, backup[..., None], axis=2)[..., 0]
        if self.pushes:
            best[:, cont] = np.where(going, best[:, cont], -np.inf)
        certified = ok.any(axis=2)
        any_certified = certified.any(axis=1)
        choice = np.argmin(np.where(certified, distance, np.inf), axis=1)
        # nothing certified: the most stable (within FALLBACK_TIE_N), nearest to full braking
        tied = best >= best.max(axis=1, keepdims=True) - FALLBACK_TIE_N
        to_brake = np.linalg.norm(candidates - brakes[-1][:, None], axis=2)
        choice = np.where(any_certified, choice, np.argmin(np.where(tied, to_brake, np.inf), axis=1))
        recovering = np.zeros(n, bool)
        if recovery:  # below the buffer, held: up the gradient of R_rest instead, if certified
            held_still = (choice >= first_brake) & (choice <= first_brake + len(brakes))  # the brakes or zero
            rec_ok = certified[:, first_rec:first_push]
            override = any_certified & held_still & rec_ok.any(axis=1) & (at_rest < self.threshold_n)
            choice = np.where(override, first_rec + np.argmax(rec_ok, axis=1), choice)
            recovering = any_certified & (choice >= first_rec) & (choice < first_push)  # also where one is the nearest
        idx = np.arange(n)
        executed = candidates[idx, choice]
        replay = ~any_certified & (plan >= 0)
        # a replay: a backup of the certified plan, braking at the fraction whose brake,
        # sustained, is now predicted safest (within FALLBACK_TIE_N: the smallest step from
        # the last action), approached from the last action by steps of BACKUP_JERK allowed
        # (on three wheels REPLAY_THREE_WHEEL_JERK);
        # a push still holding its action goes on to its switch, unless braking now is
        # predicted safer
        safest = np.stack([reserve[:, first_brake + k, k] for k in range(len(brakes))], axis=1)
        if self.pushes:
            going &= reserve[idx, cont, np.maximum(plan, 0)] >= safest.max(axis=1)
        continuing = replay & going
        braking = np.stack(brakes, axis=1)  # (N, brakes, 4)
        jump = np.abs(braking - hold[:, None]).max(axis=2)
        # a brake gentler than REPLAY_MIN_FRACTION only where it is predicted to keep the
        # crane on its wheels (FLOOR_N), or clearly safer than every harder brake
        # (REPLAY_GENTLE_GAP_N): among brakes all predicted to tip, a small lead means little
        harder = np.where(self._replayable, safest, -np.inf).max(axis=1, keepdims=True)
        eligible = self._replayable | (safest >= FLOOR_N) | (safest >= harder + REPLAY_GENTLE_GAP_N)
        safest = np.where(eligible, safest, -np.inf)
        tied = safest >= safest.max(axis=1, keepdims=True) - FALLBACK_TIE_N
        fraction = np.argmin(np.where(tied, jump, np.inf), axis=1)
        plan = np.where(replay & ~continuing, fraction, np.maximum(plan, 0))
        jerk = np.where(s.measured_least_wheel < LIFTED_N, REPLAY_THREE_WHEEL_JERK, BACKUP_JERK)
        ramp = (jerk * allowed)[:, None]
        ramped = hold + np.clip(braking[idx, plan] - hold, -ramp, ramp)
        executed = np.where(replay[:, None], np.where(continuing[:, None], held, ramped), executed)
        used = np.where(any_certified, backup[idx, choice], np.where(replay, plan, -1))
        sustained = np.where(continuing, cont, first_brake + plan)
        predicted = np.where(replay, reserve[idx, sustained, plan], best[idx, choice])
        predicted_margin = np.where(replay, margin[idx, sustained, plan], best_margin[idx, choice])
        steps = np.where(any_certified, holds[idx, choice], 0.0)
        steps = np.where(continuing, left, steps)
        push = any_certified & (choice >= first_push) & (choice < cont)
        new_left = np.where(any_certified, steps - 1, np.where(continuing, left - 1, 0)).astype(int)
        new_held = np.where(any_certified[:, None], executed, held)
        return (
            executed,
            used,
            predicted,
            predicted_margin,
            replay,
            ~any_certified & ~replay,
            recovering,
            steps * self.dt,
            push,
            new_held,
            new_left,
        )

    def _tiered_predict(
        self,
        s: ShieldState,
        candidates: np.ndarray,
        holds: np.ndarray,
        mask: np.ndarray,
        smooth: np.ndarray,
        distance: np.ndarray,
        also: np.ndarray,
        level: np.ndarray,
        room: np.ndarray,
        keep: np.ndarray,
    ) -> Prediction:
        """``_predict(s, candidates, mask, holds)`` where :meth:`_search` reads it, in two
        tiers (``search_first``): first each crane's nearest smooth candidates (every one
        within the ``search_first``-th smallest ``distance`` to the proposal, ties
        included) and those of ``also`` (N, C) (the recovery candidates of a crane below
        the buffer: they may override); then the rest of ``mask``, only for the cranes
        none of whose nearest candidates is certified. Where one is, the nearest certified
        candidate is among them (a farther one is not chosen, and an unsmooth one is
        never certified), and the other plans are read only where none is (the replay,
        the most stable candidate): the search decides as if all were predicted, and the
        plans predicted are predicted alike (``_predict``'s ``grid``: the same samples;
        the same to the last bits but for those of numpy's vectorized sin, cos and exp,
        which depend on an element's place in its array: within 1e-9 N, tested).
        """
        first_n = self.search_first
        if first_n is None or candidates.shape[1] <= first_n or s.n < SEARCH_MIN_CRANES:
            return self._predict(s, candidates, mask, holds)
        reach = np.sort(np.where(smooth.any(axis=2), distance, np.inf), axis=1)[:, first_n - 1]
        near = distance <= reach[:, None]
        first = mask & (near | also)[..., None]
        pred = self._predict(s, candidates, first, holds, grid=mask)
        found = (self._barriers(pred, level, room, keep) & smooth & near[..., None]).any(axis=(1, 2))
        later = mask & ~first & ~found[:, None, None]
        if not later.any():
            return pred
        more = self._predict(s, candidates, later, holds, grid=mask)
        return Prediction(*(np.where(later, b, a) for a, b in zip(pred, more, strict=True)))

    def _push_candidates(self, allowed: np.ndarray) -> list[tuple[np.ndarray, int]]:
        """With ``pushes``: (N, 4) actions driving the base, the slew or the luff alone,
        either sign, at the largest step whose switch to half braking stays within
        ``BACKUP_JERK`` times ``allowed`` (N,), each with its switch time [control steps]
        (``PUSH_STEPS``; module docstring)."""
        size = np.clip(np.minimum(allowed, BACKUP_JERK * allowed - BACKUPS["brake_half"]), 0.0, 1.0)
        out = []
        for j in (0, 2, 3):
            for sign in (1.0, -1.0):
                action = np.zeros((len(allowed), 4))
                action[:, j] = sign * size
                out.extend((action, steps) for steps in PUSH_STEPS)
        return out

    def rest_gradient(self, s: ShieldState) -> np.ndarray:
        """(N, 2): the gradient of R_rest (``reserve_at_rest``) [N/rad] in slew beta and
        luff alpha, by central differences of ``RECOVERY_STEP_RAD``."""
        h, n = RECOVERY_STEP_RAD, s.n
        # the four poses of every crane in one batch: beta + h, beta - h, alpha + h, alpha - h
        shift = np.repeat(np.array([[h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]]), n, axis=0)
        poses = s.take(np.tile(np.arange(n), 4))
        poses = replace(poses, beta=poses.beta + shift[:, 0], alpha=poses.alpha + shift[:, 1])
        up_beta, down_beta, up_alpha, down_alpha = self.reserve_at_rest(poses).reshape(4, n)
        return np.stack([(up_beta - down_beta) / (2.0 * h), (up_alpha - down_alpha) / (2.0 * h)], axis=-1)

    def _recovery_candidates(self, s: ShieldState, hold: np.ndarray, allowed: np.ndarray) -> list[np.ndarray]:
        """Per ``RECOVERY_RATES`` fraction c and ``RECOVERY_STEPS`` fraction k, (N, 4): the
        action that brakes the base and drives slew and luff toward the rates c (limit) g /
        max(|g|, ``RECOVERY_GRADIENT_N_PER_RAD``) up the gradient g of R_rest, reached from
        the last action by a step of at most k ``allowed``; the fastest first."""
        g = self.rest_gradient(s)
        d = g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), RECOVERY_GRADIENT_N_PER_RAD)
        zero, rates = np.zeros_like(s.v), _rates(s)
        out = []
        for c in RECOVERY_RATES:
            desired = np.stack(
                [zero, zero, c * self.limits.slew_rate_max * d[:, 0], c * self.limits.luff_rate_max * d[:, 1]], axis=-1
            )
            target = self._braking(rates - desired, BACKUPS["brake_half"])
            for k in RECOVERY_STEPS:
                out.append(hold + np.clip(target - hold, -k * allowed[:, None], k * allowed[:, None]))
        return out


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
    ['backup', 'correction', 'executed']
    >>> env.close()
    """

    def __init__(
        self,
        env: gym.Env,
        threshold_n: float = DEFAULT_THRESHOLD_N,
        recovery_fraction: float = DEFAULT_RECOVERY_FRACTION,
        recover: bool = DEFAULT_RECOVER,
        pushes: bool = DEFAULT_PUSHES,
        backups: Sequence[str] = DEFAULT_BACKUPS,
        jerk_n_per_kg: float = JERK_N_PER_KG,
    ) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not isinstance(base, ShieldableEnv):
            raise TypeError(f"StabilityShield needs a crane env (crane_state, payload_mass), got {type(base).__name__}")
        self.base: ShieldableEnv = base
        self.shield = SafetyFilter(
            base.params, base.limits, base.dt, threshold_n, recovery_fraction, recover, pushes, backups, jerk_n_per_kg
        )

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        self.shield.reset()
        return self.env.reset(**kwargs)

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


class VectorStabilityShield(gym.vector.VectorWrapper):
    """:class:`StabilityShield` for the fast vector env (``MobileBoomCraneFast-v0`` and
    its double-pendulum twin): every env's action filtered in one batch
    (:meth:`SafetyFilter.filter_batch`), from the reduced model's state; ``info["shield"]``
    holds the report's fields as arrays with a leading axis of N. Each env's certified
    plan is forgotten when it resets (a ``reset_mask`` reset, or the env's own next-step
    autoreset).

    >>> import gymnasium, crane_gym
    >>> envs = VectorStabilityShield(gymnasium.make_vec("MobileBoomCraneFast-v0", num_envs=3, vectorization_mode="vector_entry_point"))
    >>> obs, info = envs.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    >>> info["shield"]["intervened"].shape
    (3,)
    """

    def __init__(
        self,
        env: gym.vector.VectorEnv,
        threshold_n: float = DEFAULT_THRESHOLD_N,
        recovery_fraction: float = DEFAULT_RECOVERY_FRACTION,
        recover: bool = DEFAULT_RECOVER,
        pushes: bool = DEFAULT_PUSHES,
        backups: Sequence[str] = DEFAULT_BACKUPS,
        jerk_n_per_kg: float = JERK_N_PER_KG,
    ) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not all(hasattr(base, name) for name in ("crane", "params", "limits", "dt")):
            raise TypeError(f"VectorStabilityShield needs the fast crane vector env, got {type(base).__name__}")
        self.base = base
        self.shield = SafetyFilter(
            base.params, base.limits, base.dt, threshold_n, recovery_fraction, recover, pushes, backups, jerk_n_per_kg
        )
        self.shield.reset_size(self.num_envs)
        self._ended = np.zeros(self.num_envs, dtype=bool)

    def reset(self, *, seed: Any = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        mask = None if options is None else options.get("reset_mask")
        self.shield.reset(mask)
        self._ended = np.zeros(self.num_envs, dtype=bool) if mask is None else self._ended & ~np.asarray(mask)
        return self.env.reset(seed=seed, options=options)

    def state(self) -> ShieldState:
        """The filter's view of every env: the reduced model's drive, swing and wheel loads."""
        crane = self.base.crane
        d, readout = crane.drive, crane.readout()
        swing = readout.swing
        segments = 2 if self.base.params.is_double else 1
        angles = np.stack([np.stack([swing[k + 4 * j] for j in range(segments)]) for k in range(4)])
        return ShieldState(
            *(np.array(getattr(d, f), dtype=float) for f in ("v", "gamma", "beta", "beta_dot", "alpha", "alpha_dot")),
            np.stack([d.v_dot, d.gamma_dot, d.beta_ddot, d.alpha_ddot]).astype(float),
            angles,
            np.array(crane.payload_mass, dtype=float),
            readout.loads.reserves.min(axis=0),
            readout.loads.wheel_forces.min(axis=0),
        )

    def step(self, actions: Any) -> tuple[Any, Any, Any, Any, dict[str, Any]]:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 4) or not np.all(np.isfinite(a)):
            raise UserError(f"actions: expected ({self.num_envs}, 4) finite values, got shape {a.shape}")
        executed, report = self.shield.filter_batch(self.state(), a)
        obs, reward, terminated, truncated, info = self.env.step(executed.astype(np.float32))
        self.shield.reset(self._ended)  # those envs were reset by this step (next-step autoreset)
        self._ended = np.asarray(terminated | truncated) if self.base.autoreset else np.zeros(self.num_envs, bool)
        info["shield"] = report
        return obs, reward, terminated, truncated, info
