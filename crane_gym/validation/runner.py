"""Running a manoeuvre in the simulation and finding the simulated maximum payload."""

from __future__ import annotations

from dataclasses import dataclass

from crane_gym.sim import ZERO_COMMAND, CraneSim
from crane_gym.stability.swing import cable_deflection
from crane_gym.validation.manoeuvres import Manoeuvre

#: Seconds at rest before a manoeuvre starts (a static over-limit payload bucks here).
SETTLE_S = 1.0
#: Physics steps per control update while running a manoeuvre (bucking is checked every step).
CHUNK = 10


@dataclass(frozen=True)
class RunResult:
    bucked: bool
    t_bucking: float | None  #: time of the first bucking [s] from the manoeuvre's start (negative: while settling)
    max_swing_rad: float  #: largest deflection of the (upper) cable from the cart's vertical
    wheel_lift: bool  #: a wheel lifted at some control update


def run(
    sim: CraneSim, manoeuvre: Manoeuvre, alpha: float, beta: float, payload_mass: float, stop_on_bucking: bool = True
) -> RunResult:
    """Reset at rest (luff ``manoeuvre.start_alpha`` or ``alpha``, slew ``beta``), settle,
    then play the manoeuvre; bucking is watched at every physics step."""
    start = manoeuvre.start_alpha if manoeuvre.start_alpha is not None else alpha
    sim.reset(start, beta, payload_mass=payload_mass)
    t_bucking, swing, lifted = None, 0.0, False
    schedule = [(round(SETTLE_S / sim.config.dt), ZERO_COMMAND), *manoeuvre.segments]
    t0 = SETTLE_S
    for n, command in schedule:
        while n > 0:
            k = min(n, CHUNK)
            report = sim.step(command, k)
            n -= k
            state = sim.state()
            swing = max(swing, cable_deflection(state.phi, state.theta))
            lifted = lifted or state.wheel_lift
            if report.bucked and t_bucking is None:
                t_bucking = sim.t - t0
                if stop_on_bucking:
                    return RunResult(True, t_bucking, swing, lifted)
    return RunResult(t_bucking is not None, t_bucking, swing, lifted)


def simulated_max_payload(
    sim: CraneSim,
    manoeuvre: Manoeuvre,
    alpha: float,
    beta: float,
    guess: float,
    rel_tol: float = 0.01,
    cap: float = 100.0,
) -> float:
    """Largest payload [kg] that runs ``manoeuvre`` without bucking, by bisection from a
    bracket grown around ``guess`` (the analytic prediction). 0 if even 10 g bucks;
    ``cap`` if the cap does not."""

    def bucks(m: float) -> bool:
        return run(sim, manoeuvre, alpha, beta, m).bucked

    lo, hi = max(0.5 * guess, 0.01), max(1.5 * guess, 0.02)
    while bucks(lo):
        hi, lo = lo, lo / 2
        if lo < 0.01:
            return 0.0
    while not bucks(hi):
        lo, hi = hi, hi * 1.5
        if hi > cap:
            return cap
    while hi - lo > rel_tol * lo:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if not bucks(mid) else (lo, mid)
    return lo
