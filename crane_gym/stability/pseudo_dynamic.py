"""Pseudo-dynamic worst cases for the four motions (model doc, section 4; thesis ch. 3-4).

Each motion is held at its worst constant value: a fixed payload deflection plus
D'Alembert inertial forces on the bodies, fed to the static force-angle measure.
Choices the thesis leaves open, made here:

* **Straight** (bang-coast-bang, magnitude M): the crane is braking while driving
  forward, so every body (payload included: M_total is the whole system) accelerates
  by (-M, 0, 0) and its inertial force points forward. The swing 4M/g is applied
  longitudinally and laterally (theta = phi, as the thesis does), each toward the
  nearer tip-over axis: forward when the boom tip is over the front half of the cart
  (tip x >= 0), to the left when the tip is on the left (tip y >= 0).
* **Circular** (speed v, steering gamma, default gamma_max; positive gamma turns
  left): the instantaneous centre lies on the rear axle line, r_curv = l_c / tan gamma
  to the side [3.16], consistent with the front-axle kinematics [5.1]. The whole crane
  turns rigidly at omega = v / r_curv (v: speed at radius r_curv); every body gets
  the centrifugal force m omega^2 r_j away from the centre, where the thesis writes
  (m_c + m_b) v^2 / r_cm for the body (a 5% larger force for the lab cart). The
  payload swing atan(omega^2 r_p / g) uses the boom tip's radius r_p and points away
  from the centre.
* **Slew** (rate w): steady radial outward swing phi_ss [3.26]; centrifugal forces
  about the slew axis on the boom, hook and payload (at their swung positions); the
  cart does not rotate. The direction of slewing does not matter.
* **Luff** (rate a', luffing down): outward radial swing [3.30]; luffing inertia
  neglected, as in the thesis. Only |a'| enters.

Double pendulum: both segments at the single-pendulum worst angle for the total length
l = l1 + l2, the lower segment in line (phi2 = theta2 = 0) [chapter 4].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.configio import ConfigError, as_float
from crane_gym.errors import UserError
from crane_gym.stability.geometry import Configuration, Vec3, boom_tip
from crane_gym.stability.margin import MarginResult
from crane_gym.stability.model import StabilityModel
from crane_gym.stability.swing import (
    bang_coast_bang_swing,
    circular_swing,
    luff_swing,
    slew_swing,
    swing_components,
)


@dataclass(frozen=True)
class Static:
    """The crane at rest, payload hanging straight."""

    name = "static"


@dataclass(frozen=True)
class Straight:
    """Bang-coast-bang base motion with acceleration magnitude ``accel`` [m/s^2]."""

    accel: float
    name = "straight"


@dataclass(frozen=True)
class Circular:
    """Constant ``speed`` [m/s] on a circle set by steering angle ``steer`` [rad]
    (``None``: the crane's gamma_max)."""

    speed: float
    steer: float | None = None
    name = "circular"


@dataclass(frozen=True)
class Slew:
    """Slewing at constant ``rate`` [rad/s]."""

    rate: float
    name = "slew"


@dataclass(frozen=True)
class Luff:
    """Luffing down at constant ``rate`` [rad/s] (the sign is ignored)."""

    rate: float
    name = "luff"


Motion = Static | Straight | Circular | Slew | Luff
STATIC = Static()
MOTIONS: tuple[str, ...] = ("static", "straight", "circular", "slew", "luff")


#: Largest magnitudes a motion accepts (SI units): far beyond any crane's, small enough
#: that the worst-case formulas stay finite.
MAGNITUDE_MAX = {"accel": 100.0, "speed": 100.0, "steer": math.pi / 2, "rate": 100.0}


def make_motion(
    name: str,
    accel: float | None = None,
    speed: float | None = None,
    steer: float | None = None,
    rate: float | None = None,
) -> Motion:
    """Build and validate a motion from its name and magnitudes (CLI, YAML)."""
    given = {"accel": accel, "speed": speed, "steer": steer, "rate": rate}
    needs = {"static": (), "straight": ("accel",), "circular": ("speed",), "slew": ("rate",), "luff": ("rate",)}
    optional = {"circular": ("steer",)}
    if name not in needs:
        raise ConfigError("motion", f"expected one of {', '.join(MOTIONS)}, got {name!r}")
    for key, value in given.items():
        if value is None:
            if key in needs[name]:
                raise ConfigError(key, f"required for motion {name!r}")
        elif key not in needs[name] + optional.get(name, ()):
            raise ConfigError(key, f"not used by motion {name!r}")
    values = {k: as_float(v, k) for k, v in given.items() if v is not None}
    for key, value in values.items():
        if abs(value) > MAGNITUDE_MAX[key]:
            raise ConfigError(key, f"|{value:g}| exceeds {MAGNITUDE_MAX[key]:g}, beyond any crane manoeuvre")
    if name == "static":
        return STATIC
    if name == "straight":
        if values["accel"] <= 0.0:
            raise ConfigError("accel", f"must be positive, got {values['accel']}")
        return Straight(values["accel"])
    if name == "circular":
        if values["speed"] <= 0.0:
            raise ConfigError("speed", f"must be positive, got {values['speed']}")
        if "steer" in values and not 0.0 < abs(values["steer"]) < math.pi / 2:
            raise ConfigError("steer", f"must be non-zero with |steer| < pi/2 rad, got {values['steer']}")
        return Circular(values["speed"], values.get("steer"))
    if name == "slew":
        return Slew(values["rate"])
    return Luff(values["rate"])


@dataclass(frozen=True)
class Loading:
    """A configuration held at a worst case: the swing used and each body's
    acceleration (cart frame; ``None`` when all are at rest)."""

    phi: Any
    theta: Any
    configuration: Configuration
    accelerations: tuple[Vec3, ...] | None


def _radial(positions: tuple[Vec3, ...], centre: tuple[Any, Any], omega2: Any, skip_first: bool) -> tuple[Vec3, ...]:
    """Centripetal accelerations -omega^2 (r_j - centre) of bodies turning about a
    vertical axis through ``centre``; the first body (the cart) optionally at rest."""
    accs = []
    for j, (x, y, _) in enumerate(positions):
        if skip_first and j == 0:
            accs.append((0.0, 0.0, 0.0))
        else:
            accs.append((-omega2 * (x - centre[0]), -omega2 * (y - centre[1]), 0.0 * x))
    return tuple(accs)


def _swing_and_accelerations(model: StabilityModel, alpha: Any, beta: Any, motion: Motion) -> tuple[Any, Any, Any]:
    """Worst-case (phi, theta) and a function of the positions giving accelerations."""
    p = model.params
    _, tip = boom_tip(p, alpha, beta, np)
    if isinstance(motion, Static):
        return 0.0, 0.0, None
    if isinstance(motion, Straight):
        swing = bang_coast_bang_swing(motion.accel, p.g)
        phi = np.where(tip[0] >= 0.0, swing, -swing)
        theta = np.where(tip[1] >= 0.0, swing, -swing)
        return phi, theta, lambda pos: tuple((-motion.accel, 0.0, 0.0) for _ in pos)
    if isinstance(motion, Circular):
        gamma = p.gamma_max if motion.steer is None else motion.steer
        centre = (-p.l_c / 2, p.l_c / math.tan(gamma))  # [3.16], rear axle line
        omega2 = (motion.speed * math.tan(gamma) / p.l_c) ** 2
        rx, ry = tip[0] - centre[0], tip[1] - centre[1]
        r_p = np.hypot(rx, ry)
        phi, theta = swing_components(circular_swing(math.sqrt(omega2), r_p, p.g), rx / r_p, ry / r_p)
        return phi, theta, lambda pos: _radial(pos, centre, omega2, skip_first=False)
    cb, sb = np.cos(beta), np.sin(beta)
    radius = p.l_a2 + p.l_b * np.cos(alpha)  # slew axis to boom tip, horizontally
    if isinstance(motion, Slew):
        phi, theta = swing_components(slew_swing(motion.rate, radius, p.l, p.g), cb, sb)
        omega2 = motion.rate**2
        return phi, theta, lambda pos: _radial(pos, (p.l_a, 0.0), omega2, skip_first=True)
    phi, theta = swing_components(luff_swing(motion.rate, p.l_b, p.l, p.g), cb, sb)
    return phi, theta, None


def worst_case(model: StabilityModel, alpha: Any, beta: Any, motion: Motion) -> Loading:
    """The pseudo-dynamic loading of ``motion`` at luff ``alpha``, slew ``beta`` [rad]."""
    alpha, beta = np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float)
    for name, v in (("alpha", alpha), ("beta", beta)):
        if not np.all(np.isfinite(v)):
            raise UserError(f"{name}: must be finite")
    phi, theta, accelerations = _swing_and_accelerations(model, alpha, beta, motion)
    swing = float(np.max(np.hypot(phi, theta)))
    if not swing < math.pi / 2:
        field = {Straight: "accel", Circular: "speed"}.get(type(motion), "rate")
        raise UserError(
            f"{field}: the worst-case swing of this motion, {swing:.3g} rad, reaches the horizontal; "
            "the pseudo-dynamic worst case holds below pi/2 rad"
        )
    config = model.configuration(alpha, beta, phi, theta)
    accs = None if accelerations is None else accelerations(config.positions)
    return Loading(phi, theta, config, accs)


def pseudo_dynamic_margin(model: StabilityModel, alpha: Any, beta: Any, m_p: Any, motion: Motion) -> MarginResult:
    """Force-angle margin of the worst case of ``motion`` carrying payload ``m_p``."""
    loading = worst_case(model, alpha, beta, motion)
    return model.evaluate(loading.configuration, np.asarray(m_p, dtype=float), loading.accelerations)
