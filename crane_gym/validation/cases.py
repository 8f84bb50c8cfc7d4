"""Validation cases: the analytic prediction against the simulated maximum payload
(the thesis's chapter-5 comparison).

A case is a motion with its magnitudes at one (alpha, beta). The prediction is the
pseudo-dynamic max payload (for slewing, the worst of beta 0/90/270, as the thesis
predicts it); the simulation raises the payload by bisection until the crane bucks
at rest or during the manoeuvre (``runner.simulated_max_payload``).

How each motion is played in the simulation (``manoeuvres``):

* static: 3 s at rest.
* straight: bang-coast-bang at ``accel`` to ``speed``, braking in phase with the swing.
* circular: accelerate at 0.25 m/s^2, steer in at 0.1 rad/s to gamma_max, hold 6 s.
  The analytic speed is taken at the turning radius r_curv (rear axle); the front axle,
  which [5.1] drives, runs at speed / cos(gamma) for the same yaw rate.
* slew: from the case's beta accelerate at ``accel`` to ``rate``, one full turn, brake.
* luff: from 90 deg down to the case's alpha at ``accel`` up to ``rate``, braking at
  ``accel`` to stop there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, replace

from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.sim import CraneSim, SimConfig
from crane_gym.stability import Motion, StabilityModel, make_motion, max_payload, worst_beta_max_payload
from crane_gym.validation import manoeuvres as mv
from crane_gym.validation.runner import run, simulated_max_payload

MOTIONS = ("static", "straight", "circular", "slew", "luff")
#: Defaults of the manoeuvre magnitudes, per motion (the issue's thesis cases).
DEFAULTS = {
    "static": {},
    "straight": {"accel": 1.0, "speed": 1.0},
    "circular": {"speed": 2.0},
    "slew": {"accel": 0.5, "rate": 0.73},
    "luff": {"accel": 0.25, "rate": 0.59},
}
#: Start of the luffing manoeuvre [rad].
LUFF_START = math.pi / 2
#: Simulation settings of the validation: the luff range spans -5..90 deg (so that luffing
#: down to 0 deg ends inside it, not on the range's braking), and the front axle may
#: exceed 3 m/s (the circular case drives it at speed / cos(gamma_max)).
VALIDATION_SIM = SimConfig(luff_min=math.radians(-5.0), luff_max=LUFF_START, speed_max=4.0)


@dataclass(frozen=True)
class Case:
    """One comparison. Angles in degrees (as the CLI and the JSON report them)."""

    motion: str
    alpha_deg: float
    beta_deg: float
    pendulum: str = "single"
    accel: float | None = None
    speed: float | None = None
    rate: float | None = None

    def __post_init__(self) -> None:
        if self.motion not in MOTIONS:
            raise UserError(f"motion: expected one of {', '.join(MOTIONS)}, got {self.motion!r}")
        for key, value in DEFAULTS[self.motion].items():
            if getattr(self, key) is None:
                object.__setattr__(self, key, value)
        for key in ("accel", "speed", "rate"):
            value = getattr(self, key)
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise UserError(f"--{key}: must be a positive number, got {value}")
        if not 0.0 <= self.alpha_deg <= 80.0:
            raise UserError(f"--alpha: must lie in [0, 80] deg, got {self.alpha_deg}")

    def analytic_motion(self) -> Motion:
        if self.motion == "straight":
            return make_motion("straight", accel=self.accel)
        if self.motion == "circular":
            return make_motion("circular", speed=self.speed)
        if self.motion in ("slew", "luff"):
            return make_motion(self.motion, rate=self.rate)
        return make_motion("static")

    def manoeuvre(self, params: CraneParams, dt: float) -> mv.Manoeuvre:
        if self.motion == "straight":
            return mv.bang_coast_bang(self.accel, self.speed, params.l, params.g, dt, settle=4.0)
        if self.motion == "circular":
            gamma = params.gamma_max
            return mv.circular(self.speed / math.cos(gamma), gamma, dt, hold_s=6.0)
        if self.motion == "slew":
            return mv.slew(self.accel, self.rate, dt)
        if self.motion == "luff":
            return mv.luff_down(self.accel, self.rate, LUFF_START, math.radians(self.alpha_deg), dt)
        return mv.hold(3.0, dt)

    def predicted_kg(self, params: CraneParams) -> float:
        model = StabilityModel(params.replace(pendulum=self.pendulum))
        alpha = math.radians(self.alpha_deg)
        if self.motion == "slew":
            return float(worst_beta_max_payload(model, alpha, self.analytic_motion()).max_payload_kg)
        return float(max_payload(model, alpha, math.radians(self.beta_deg), self.analytic_motion()).max_payload_kg)


@dataclass(frozen=True)
class Outcome:
    alpha_deg: float
    beta_deg: float
    predicted_kg: float
    simulated_kg: float
    motion: str
    pendulum: str


_SIMS: dict[tuple[CraneParams, SimConfig], CraneSim] = {}


def _sim(params: CraneParams) -> CraneSim:
    """One simulation per crane and process, reused across cases (reset restores it)."""
    key = (params, VALIDATION_SIM)
    if key not in _SIMS:
        _SIMS[key] = CraneSim(params, VALIDATION_SIM)
    return _SIMS[key]


def evaluate(case: Case, params: CraneParams) -> Outcome:
    """Predicted and simulated max payload of one case."""
    crane = params.replace(pendulum=case.pendulum)
    predicted = case.predicted_kg(params)
    sim = _sim(crane)
    simulated = simulated_max_payload(
        sim, case.manoeuvre(crane, sim.config.dt), math.radians(case.alpha_deg), math.radians(case.beta_deg), predicted
    )
    return Outcome(case.alpha_deg, case.beta_deg, predicted, simulated, case.motion, case.pendulum)


def _evaluate_star(args: tuple[Case, CraneParams]) -> Outcome:
    return evaluate(*args)


def evaluate_all(cases: Sequence[Case], params: CraneParams, workers: int = 2, progress: bool = True) -> list[Outcome]:
    """Every case, in order, on ``workers`` processes, with a progress bar
    (:func:`crane_gym.experiments.rollout.run_parallel`)."""
    from crane_gym.experiments.rollout import run_parallel

    return run_parallel(_evaluate_star, [(c, params) for c in cases], workers, "validate", progress, unit="case")


def sweep(case: Case, values: Iterable[float]) -> list[Case]:
    """The case at each beta (static, straight, circular) or alpha (slew, luff) [deg]."""
    key = "alpha_deg" if case.motion in ("slew", "luff") else "beta_deg"
    return [replace(case, **{key: float(v)}) for v in values]


def max_swing(params: CraneParams, accel: float, speed: float) -> float:
    """Largest cable deflection [rad] in a bang-coast-bang run with in-phase timing,
    boom over the rear (alpha 30 deg, where nothing tips), payload 1 kg."""
    with CraneSim(params, VALIDATION_SIM) as sim:
        manoeuvre = mv.bang_coast_bang(accel, speed, params.l, params.g, sim.config.dt, settle=4.0)
        return run(sim, manoeuvre, math.radians(30.0), math.pi, 1.0, stop_on_bucking=False).max_swing_rad


def as_json(outcomes: Sequence[Outcome]) -> dict:
    return {"cases": [asdict(o) for o in outcomes]}
