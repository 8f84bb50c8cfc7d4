"""Crane geometry in the cart frame (model doc, section 2).

Vectors are tuples of three components ``(x, y, z)``. Each component is a float or a
numpy array; all arithmetic is plain ``+ - *`` so one formula serves both the scalar
fast path (``xp=math``) and batches (``xp=numpy``, leading dimensions broadcast).
"""

from __future__ import annotations

import math
from types import ModuleType
from typing import Any, NamedTuple

from crane_gym.params import CraneParams

Vec3 = tuple[Any, Any, Any]

#: Names of the bodies, in the order used for masses, positions and accelerations.
SINGLE_BODIES: tuple[str, ...] = ("cart", "boom", "payload")
DOUBLE_BODIES: tuple[str, ...] = ("cart", "boom", "hook", "payload")

#: Names of the tip-over axes, edge i joining wheel i to wheel i + 1 (clockwise).
AXIS_NAMES: tuple[str, ...] = ("left", "front", "right", "rear")


def support_polygon(p: CraneParams) -> tuple[Vec3, ...]:
    """Wheel contacts w1..w4, clockwise seen from above: rear-left, front-left,
    front-right, rear-right (section 2)."""
    x, y = p.l_c / 2, p.b_c / 2
    return ((-x, y, 0.0), (x, y, 0.0), (x, -y, 0.0), (-x, -y, 0.0))


def gravity_vector(p: CraneParams, slope_pitch: float = 0.0, slope_roll: float = 0.0) -> Vec3:
    """Gravity in the cart frame on tilted ground.

    The world is the cart frame rotated by ``R = Ry(-slope_pitch) Rx(slope_roll)``:
    positive pitch lifts the front, positive roll lifts the left side. Returns
    ``R^T (0, 0, -g)``.
    """
    sp, cp = math.sin(slope_pitch), math.cos(slope_pitch)
    sr, cr = math.sin(slope_roll), math.cos(slope_roll)
    return (-p.g * sp * cr, -p.g * sr, -p.g * cp * cr)


def cable_direction(phi: Any, theta: Any, xp: ModuleType) -> Vec3:
    """d = Ry(-phi) Rx(theta) (0, 0, -1) = (sin phi cos theta, sin theta, -cos phi cos theta)."""
    ct = xp.cos(theta)
    return (xp.sin(phi) * ct, xp.sin(theta), -xp.cos(phi) * ct)


def swing_angles(d: Vec3, d_dot: Vec3, xp: ModuleType = math) -> tuple[Any, Any, Any, Any]:
    """(phi, theta, phi', theta') of a unit cable direction d = (sin phi cos theta,
    sin theta, -cos phi cos theta) and its rate d', both in the same frame (the inverse
    of :func:`cable_direction`)."""
    dx, dy, dz = d
    theta = xp.asin(min(1.0, max(-1.0, dy))) if xp is math else xp.arcsin(xp.clip(dy, -1.0, 1.0))
    phi = xp.atan2(dx, -dz) if xp is math else xp.arctan2(dx, -dz)
    h2 = dx * dx + dz * dz
    return phi, theta, (-dz * d_dot[0] + dx * d_dot[2]) / h2, d_dot[1] / xp.sqrt(h2)


def unrotate_like_cable(v: Vec3, phi: Any, theta: Any, xp: ModuleType) -> Vec3:
    """Apply (Ry(-phi) Rx(theta))^T = Rx(-theta) Ry(phi) to ``v``: a vector in the frame
    of segment 1 (the inverse of ``_rotate_like_cable``)."""
    cp, sp, ct, st = xp.cos(phi), xp.sin(phi), xp.cos(theta), xp.sin(theta)
    x, y, z = v
    x, z = cp * x + sp * z, -sp * x + cp * z
    return (x, ct * y + st * z, -st * y + ct * z)


def _rotate_like_cable(v: Vec3, phi: Any, theta: Any, xp: ModuleType) -> Vec3:
    """Apply Ry(-phi) Rx(theta) to ``v`` (segment-2 angles are relative to segment 1)."""
    cp, sp, ct, st = xp.cos(phi), xp.sin(phi), xp.cos(theta), xp.sin(theta)
    x, y, z = v
    y, z = ct * y - st * z, st * y + ct * z
    return (cp * x - sp * z, y, sp * x + cp * z)


class Configuration(NamedTuple):
    """Positions of the bodies' centres of mass, plus the boom tip (cart frame, m)."""

    bodies: tuple[str, ...]
    positions: tuple[Vec3, ...]
    tip: Vec3

    def position(self, body: str) -> Vec3:
        return self.positions[self.bodies.index(body)]


def boom_tip(p: CraneParams, alpha: Any, beta: Any, xp: ModuleType = math) -> tuple[Vec3, Vec3]:
    """Boom centre of mass and tip: B + l_bcom u and B + l_b u, with boom foot
    B = S + Rz(beta) (l_a2, 0, h) and direction u = (cos a cos b, cos a sin b, sin a)."""
    ca, sa, cb, sb = xp.cos(alpha), xp.sin(alpha), xp.cos(beta), xp.sin(beta)
    fx, fy, fz = p.l_a + p.l_a2 * cb, p.l_a2 * sb, 2 * p.r + p.h
    ux, uy, uz = ca * cb, ca * sb, sa
    c, t = p.l_bcom, p.l_b
    return (fx + c * ux, fy + c * uy, fz + c * uz), (fx + t * ux, fy + t * uy, fz + t * uz)


def configuration(
    p: CraneParams,
    alpha: Any,
    beta: Any,
    phi: Any = 0.0,
    theta: Any = 0.0,
    phi2: Any = 0.0,
    theta2: Any = 0.0,
    xp: ModuleType = math,
) -> Configuration:
    """Centres of mass for luff ``alpha``, slew ``beta`` and swing angles (rad).

    ``phi``/``theta``: longitudinal/lateral swing of the (upper) cable in the cart frame;
    ``phi2``/``theta2``: lower segment relative to the upper one (double pendulum only).
    """
    boom, tip = boom_tip(p, alpha, beta, xp)
    return hanging(p, boom, tip, phi, theta, phi2, theta2, xp)


def hanging(
    p: CraneParams,
    boom: Vec3,
    tip: Vec3,
    phi: Any = 0.0,
    theta: Any = 0.0,
    phi2: Any = 0.0,
    theta2: Any = 0.0,
    xp: ModuleType = math,
) -> Configuration:
    """:func:`configuration` from the boom's centre of mass and tip (:func:`boom_tip`),
    already computed for the pose: the swung bodies hang from the tip."""
    cart = (p.l_com, p.b_com, 2 * p.r)
    dx, dy, dz = cable_direction(phi, theta, xp)
    tx, ty, tz = tip
    if p.pendulum == "single":
        ln = p.l
        payload = (tx + ln * dx, ty + ln * dy, tz + ln * dz)
        return Configuration(SINGLE_BODIES, (cart, boom, payload), tip)
    ln = p.l1
    hook = (tx + ln * dx, ty + ln * dy, tz + ln * dz)
    ex, ey, ez = _rotate_like_cable(cable_direction(phi2, theta2, xp), phi, theta, xp)
    payload = (hook[0] + p.l2 * ex, hook[1] + p.l2 * ey, hook[2] + p.l2 * ez)
    return Configuration(DOUBLE_BODIES, (cart, boom, hook, payload), tip)


def body_masses(p: CraneParams, m_p: Any) -> tuple[Any, ...]:
    """Masses in body order: cart, boom, [hook], payload."""
    if p.pendulum == "single":
        return (p.m_c, p.m_b, m_p)
    return (p.m_c, p.m_b, p.m1, m_p)
