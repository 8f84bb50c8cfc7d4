"""Accelerations of the cable masses from the cable tensions (massless, rigid cables).

Given the boom tip's acceleration a_T and the current positions and velocities, the
tensions follow from keeping the cable lengths fixed; the D'Alembert force of each
cable mass then needs no noisy finite difference. Single pendulum, payload m at
p = T + l d (d unit, pointing from the tip to the payload):

    m a_p = m g - tau d,    d . (a_p - a_T) = -l |d'|^2
    =>  tau = m ((g - a_T) . d + l |d'|^2),

and the payload's D'Alembert force m (g - a_p) = tau d lies along the cable. Double
pendulum, hook m1 at h = T + l1 d1, payload m2 at p = h + l2 d2, with c = d1 . d2:

    tau1 / m1 - c tau2 / m1           = (g - a_T) . d1 + l1 |d1'|^2
    -c tau1 / m1 + (1/m1 + 1/m2) tau2 = l2 |d2'|^2

a_h = g - (tau1 d1 - tau2 d2) / m1 and a_p = g - tau2 d2 / m2. Vectors are tuples of
floats in one frame; velocities are inertial (world) velocities, in any frame.
"""

from __future__ import annotations

import math
from typing import Any

from crane_gym.stability.geometry import Vec3


def _unit_and_rate(a: Vec3, b: Vec3, va: Vec3, vb: Vec3) -> tuple[Vec3, float, float]:
    """Unit vector from a to b, the segment length and |d'|^2 l (= |v_rel|^2 / l)."""
    dx, dy, dz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    length = math.sqrt(dx * dx + dy * dy + dz * dz)
    wx, wy, wz = vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]
    # relative speed along the cable is zero for a rigid cable; remove it anyway
    along = (wx * dx + wy * dy + wz * dz) / length
    transverse2 = wx * wx + wy * wy + wz * wz - along * along
    return (dx / length, dy / length, dz / length), length, transverse2 / length


def single_from_tension(gravity: Vec3, a_tip: Vec3, d: Vec3, centripetal: Any) -> Vec3:
    """Payload acceleration for cable direction ``d`` (unit) and ``centripetal`` = l |d'|^2
    (module docstring); components may be numpy arrays."""
    k = sum((gravity[i] - a_tip[i]) * d[i] for i in range(3)) + centripetal  # tau / m
    return (gravity[0] - k * d[0], gravity[1] - k * d[1], gravity[2] - k * d[2])


def double_from_tension(
    gravity: Vec3, a_tip: Vec3, d1: Vec3, d2: Vec3, c1: Any, c2: Any, m1: float, m2: Any
) -> tuple[Vec3, Vec3]:
    """Hook and payload accelerations for segment directions ``d1``, ``d2`` (unit) and
    ``c1``, ``c2`` = l1 |d1'|^2, l2 |d2'|^2 (module docstring); components may be arrays."""
    c = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
    r1 = sum((gravity[k] - a_tip[k]) * d1[k] for k in range(3)) + c1
    # [[1/m1, -c/m1], [-c/m1, 1/m1 + 1/m2]] (tau1, tau2) = (r1, c2)
    a11, a12, a22 = 1.0 / m1, -c / m1, 1.0 / m1 + 1.0 / m2
    det = a11 * a22 - a12 * a12
    tau1 = (r1 * a22 - a12 * c2) / det
    tau2 = (a11 * c2 - a12 * r1) / det
    a_hook = tuple(gravity[k] - (tau1 * d1[k] - tau2 * d2[k]) / m1 for k in range(3))
    a_payload = tuple(gravity[k] - tau2 * d2[k] / m2 for k in range(3))
    return a_hook, a_payload


def payload_acceleration(gravity: Vec3, a_tip: Vec3, tip: Vec3, payload: Vec3, v_tip: Vec3, v_payload: Vec3) -> Vec3:
    """Acceleration of a single-pendulum payload (module docstring)."""
    d, _, centripetal = _unit_and_rate(tip, payload, v_tip, v_payload)
    return single_from_tension(gravity, a_tip, d, centripetal)


def double_pendulum_accelerations(
    gravity: Vec3,
    a_tip: Vec3,
    tip: Vec3,
    hook: Vec3,
    payload: Vec3,
    v_tip: Vec3,
    v_hook: Vec3,
    v_payload: Vec3,
    m1: float,
    m2: float,
) -> tuple[Vec3, Vec3]:
    """Accelerations of hook and payload (module docstring)."""
    d1, _, c1 = _unit_and_rate(tip, hook, v_tip, v_hook)
    d2, _, c2 = _unit_and_rate(hook, payload, v_hook, v_payload)
    return double_from_tension(gravity, a_tip, d1, d2, c1, c2, m1, m2)
