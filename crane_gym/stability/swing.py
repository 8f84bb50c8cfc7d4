"""Closed-form worst-case payload swing of the pseudo-dynamic method (model doc, section 4).

All angles in radians, accelerations in m/s^2, rates in rad/s, lengths in m. The
functions accept floats or numpy arrays.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from crane_gym.errors import UserError


def bang_coast_bang_swing(accel: Any, g: float) -> Any:
    """|phi_max| = 4 M / g for in-phase bang-coast-bang steps of magnitude M [3.15].

    Each step of the linear pendulum phi'' + w^2 phi = -a(t)/l swings it by up to
    2 M / g; with accel/decel pulses of (n + 1/2) periods and a coast of n periods
    the four steps add.
    """
    return 4.0 * np.abs(accel) / g


def circular_swing(omega: Any, r_p: Any, g: float) -> Any:
    """phi = atan(F_p / (m_p g)) with F_p = m_p omega^2 r_p [3.19]-[3.20]
    (omega = v / r_curv, so v_p = v r_p / r_curv)."""
    return np.arctan(np.square(omega) * r_p / g)


def slew_swing(rate: Any, radius: Any, l: float, g: float) -> Any:
    """Steady radial swing phi_ss = R w^2 / (g - l w^2) while slewing at rate w [3.26]
    (small-angle solution of g sin phi = R w^2 cos phi + l w^2 sin phi cos phi)."""
    w2 = np.square(rate)
    if np.any(l * w2 >= g):
        raise UserError(f"rate: slewing at {np.max(np.abs(rate)):.3g} rad/s reaches the pendulum frequency sqrt(g/l)")
    return radius * w2 / (g - l * w2)


def luff_swing(rate: Any, l_b: float, l: float, g: float) -> Any:
    """Worst swing luffing down from 90 deg at constant rate a' [3.30]:
    phi_max = l_b a'^2 / (g - l a'^2) (a' / w_n + 1), w_n = sqrt(g / l).
    The luffing acceleration does not enter (a'' = 0 in [3.27])."""
    rate = np.abs(rate)
    w2 = np.square(rate)
    if np.any(l * w2 >= g):
        raise UserError(f"rate: luffing at {np.max(rate):.3g} rad/s reaches the pendulum frequency sqrt(g/l)")
    return l_b * w2 / (g - l * w2) * (rate / np.sqrt(g / l) + 1.0)


def cable_deflection(phi: Any, theta: Any, xp: Any = math) -> Any:
    """Angle [rad] between a cable at swing (phi, theta) (section 2) and the frame's vertical:
    acos(cos phi cos theta) (floats with ``xp=math``, arrays with ``xp=numpy``)."""
    if xp is math:
        return math.acos(max(-1.0, min(1.0, math.cos(phi) * math.cos(theta))))
    return np.arccos(np.clip(np.cos(phi) * np.cos(theta), -1.0, 1.0))


def swing_components(angle: Any, ex: Any, ey: Any) -> tuple[Any, Any]:
    """(phi, theta) of a cable deflected by ``angle`` from the vertical toward the
    horizontal unit direction (ex, ey) of the cart frame.

    The cable direction (sin angle ex, sin angle ey, -cos angle) equals
    (sin phi cos theta, sin theta, -cos phi cos theta) of section 2.
    """
    s = np.sin(angle)
    theta = np.arcsin(s * ey)
    phi = np.arctan2(s * ex, np.cos(angle))
    return phi, theta


def double_pendulum_modes(l1: float, l2: float, m1: float, m2: Any, g: float) -> tuple[np.ndarray, np.ndarray]:
    """Natural frequencies [rad/s] (ascending) and mode shapes (columns: phi1, phi2 with
    phi2 relative to the upper segment) of the linearized double pendulum [4.1]-[4.2]:
    (phi1, phi2)'' = -K (phi1, phi2) with
    K = [[g/l1, -(g/l1)(m2/m1)], [-g/l1, g/l2 + (g/l1)(m2/m1) + (g/l2)(m2/m1)]].
    A float ``m2`` gives shapes (2,) and (2, 2); an array of payloads (N,) gives (N, 2)
    and (N, 2, 2), one eigenproblem each."""
    mu = np.asarray(m2, dtype=float) / m1
    k = np.empty((*mu.shape, 2, 2))
    k[..., 0, 0], k[..., 0, 1] = g / l1, -(g / l1) * mu
    k[..., 1, 0], k[..., 1, 1] = -g / l1, g / l2 + (g / l1) * mu + (g / l2) * mu
    w2, shapes = np.linalg.eig(k)
    order = np.argsort(w2.real, axis=-1)
    w2 = np.take_along_axis(w2.real, order, axis=-1)
    return np.sqrt(w2), np.take_along_axis(shapes.real, order[..., None, :], axis=-1)


def bang_coast_bang_timed_swing(accel: Any, t_accel: Any, l: float, g: float) -> Any:
    """Largest swing of the linear pendulum when the accel and decel steps last
    ``t_accel`` and the coast puts braking in phase (at the rear extreme):
    (2 |sin(w t_accel / 2)| + 2) M / g, which is 4 M / g [3.15] for t_accel = (n + 1/2) periods."""
    w = np.sqrt(g / l)
    return (2.0 * np.abs(np.sin(w * t_accel / 2.0)) + 2.0) * np.abs(accel) / g
