"""Quaternions (x, y, z, w), as PyBullet orders them, in plain floats."""

from __future__ import annotations

import math

Quat = tuple[float, float, float, float]


def axis_angle(axis: tuple[float, float, float], angle: float) -> Quat:
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def multiply(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def conjugate(q: Quat) -> Quat:
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q: Quat, v: tuple[float, float, float]) -> tuple[float, float, float]:
    """q v q*: v rotated by q."""
    x, y, z, w = q
    tx, ty, tz = 2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])
    return (v[0] + w * tx + y * tz - z * ty, v[1] + w * ty + z * tx - x * tz, v[2] + w * tz + x * ty - y * tx)


def cable_orientation(phi: float, theta: float) -> Quat:
    """Ry(-phi) Rx(theta): maps (0, 0, -1) to the cable direction d of section 2."""
    return multiply(axis_angle((0.0, 1.0, 0.0), -phi), axis_angle((1.0, 0.0, 0.0), theta))


def boom_orientation(alpha: float, beta: float) -> Quat:
    """Rz(beta) Ry(-alpha): the boom frame in the cart frame."""
    return multiply(axis_angle((0.0, 0.0, 1.0), beta), axis_angle((0.0, 1.0, 0.0), -alpha))
