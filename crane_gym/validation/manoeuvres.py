"""Command profiles of the thesis's chapter-5 comparison, as piecewise-constant commands.

Each profile is a list of segments (number of physics steps, command). Ramps are cut
to whole steps with the acceleration adjusted so that a rate ends exactly where it
should (the Drive integrates rate += accel dt), so a stopped motion stays stopped.
Every profile ends with a hold at zero command, where the swing keeps ringing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from crane_gym.dynamics.drive import Command
from crane_gym.errors import UserError

Segment = tuple[int, Command]


@dataclass(frozen=True)
class Manoeuvre:
    """A named command profile, with the start pose it is meant for."""

    name: str
    segments: tuple[Segment, ...]
    start_alpha: float | None = None  #: luff angle to start from [rad] (None: the case's alpha)

    def duration(self, dt: float) -> float:
        return dt * sum(n for n, _ in self.segments)


def _ramp(delta: float, accel: float, dt: float) -> tuple[int, float]:
    """Steps and exact acceleration that change a rate by ``delta`` at about |accel|."""
    n = max(1, math.ceil(abs(delta) / (abs(accel) * dt) - 1e-9))
    return n, delta / (n * dt)


def _steps(seconds: float, dt: float) -> int:
    return max(0, round(seconds / dt))


def hold(seconds: float, dt: float) -> Manoeuvre:
    """Standing still (the static case)."""
    return Manoeuvre("static", ((_steps(seconds, dt), Command(0.0, 0.0, 0.0, 0.0)),))


def bang_coast_bang_coast_time(accel: float, speed: float, cable: float, g: float) -> float:
    """Coast [s] that puts the braking step in phase with the swing.

    After accelerating by M for t_a = V / M the linear pendulum swings freely with
    phi = A cos(w t + delta) from phi_a = -(M/g)(1 - cos w t_a), phi_a' = -(M/g) w sin w t_a.
    Braking (which shifts the equilibrium to +M/g) adds most when it starts at the rear
    extreme phi = -A, i.e. at w t + delta = pi: for t_a = (n + 1/2) periods the coast is
    a whole number of periods and the swing reaches 4 M / g [3.15].
    """
    w = math.sqrt(g / cable)
    t_a = speed / accel
    phi_a = -(accel / g) * (1.0 - math.cos(w * t_a))
    rate_a = -(accel / g) * w * math.sin(w * t_a)
    delta = math.atan2(-rate_a / w, phi_a)
    return ((math.pi - delta) % (2 * math.pi)) / w


def bang_coast_bang(accel: float, speed: float, cable: float, g: float, dt: float, settle: float) -> Manoeuvre:
    """Accelerate at ``accel`` to ``speed``, coast in phase, brake to rest, then hold."""
    n, a = _ramp(speed, accel, dt)
    coast = _steps(bang_coast_bang_coast_time(a, speed, cable, g), dt)
    zero = Command(0.0, 0.0, 0.0, 0.0)
    segments = (
        (n, Command(a, 0.0, 0.0, 0.0)),
        (coast, zero),
        (n, Command(-a, 0.0, 0.0, 0.0)),
        (_steps(settle, dt), zero),
    )
    return Manoeuvre("straight", segments)


def circular(
    speed: float, steer: float, dt: float, hold_s: float, accel: float = 0.25, steer_rate: float = 0.1
) -> Manoeuvre:
    """Accelerate gently to front-axle ``speed``, steer in to ``steer``, hold the circle."""
    n_v, a = _ramp(speed, accel, dt)
    n_g, s = _ramp(steer, steer_rate, dt)
    zero = Command(0.0, 0.0, 0.0, 0.0)
    return Manoeuvre(
        "circular", ((n_v, Command(a, 0.0, 0.0, 0.0)), (n_g, Command(0.0, s, 0.0, 0.0)), (_steps(hold_s, dt), zero))
    )


def slew(accel: float, rate: float, dt: float, angle: float = 2 * math.pi, settle: float = 2.0) -> Manoeuvre:
    """Accelerate the slew at ``accel`` to ``rate``, slew ``angle`` in all, brake, hold."""
    n, a = _ramp(rate, accel, dt)
    ramp_angle = rate * n * dt  # accelerating and braking together
    coast = _steps(max(angle - ramp_angle, 0.0) / abs(rate), dt)
    zero = Command(0.0, 0.0, 0.0, 0.0)
    segments = (
        (n, Command(0.0, 0.0, a, 0.0)),
        (coast, zero),
        (n, Command(0.0, 0.0, -a, 0.0)),
        (_steps(settle, dt), zero),
    )
    return Manoeuvre("slew", segments)


def luff_down(accel: float, rate: float, start: float, to: float, dt: float, settle: float = 3.0) -> Manoeuvre:
    """Luff down from ``start`` to ``to`` [rad]: accelerate at ``accel`` up to ``rate``
    (triangular if the distance is short), coast, brake at ``accel`` to stop at ``to``."""
    distance = start - to
    if distance <= 0.0:
        raise UserError(f"luff: start {start} rad must lie above the target {to} rad")
    accel, rate = abs(accel), abs(rate)
    peak = min(rate, math.sqrt(distance * accel))
    n, a = _ramp(peak, accel, dt)
    coast = _steps((distance - peak * n * dt) / peak, dt)
    zero = Command(0.0, 0.0, 0.0, 0.0)
    segments = (
        (n, Command(0.0, 0.0, 0.0, -a)),
        (coast, zero),
        (n, Command(0.0, 0.0, 0.0, a)),
        (_steps(settle, dt), zero),
    )
    return Manoeuvre("luff", segments, start_alpha=start)
