"""D'Alembert net wrench: the force-angle inputs from gravity and body accelerations.

The force-angle measure wants the net force ``f_r`` and net moment ``n_r`` at the
system centre of mass ``P_c``, excluding ground reactions (model doc, section 3). With
point masses ``m_j`` at ``r_j`` accelerating by ``a_j`` in the cart frame, each body
contributes gravity plus its inertial force, ``F_j = m_j (g - a_j)``, so

    P_c = sum m_j r_j / M,    f_r = sum F_j,    n_r = sum (r_j - P_c) x F_j.

Rotational inertia of the bodies is neglected, as in the thesis's pseudo-dynamic model.
Components may be floats or broadcastable numpy arrays (see ``geometry``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from crane_gym.stability.geometry import Vec3


def cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def net_wrench(
    masses: Sequence[Any],
    positions: Sequence[Vec3],
    gravity: Vec3,
    accelerations: Sequence[Vec3] | None = None,
) -> tuple[Vec3, Vec3, Vec3]:
    """``(P_c, f_r, n_r)`` for point masses under gravity and D'Alembert forces.

    ``accelerations`` are the bodies' accelerations in the cart frame (same order as
    ``masses``); ``None`` means all at rest, where ``n_r`` is exactly zero.
    """
    total = cx = cy = cz = 0.0
    for m, (x, y, z) in zip(masses, positions, strict=True):
        total = total + m
        cx = cx + m * x
        cy = cy + m * y
        cz = cz + m * z
    cx, cy, cz = cx / total, cy / total, cz / total
    gx, gy, gz = gravity
    if accelerations is None:
        zero = 0.0 * cx
        return (cx, cy, cz), (total * gx, total * gy, total * gz), (zero, zero, zero)
    fx = fy = fz = nx = ny = nz = 0.0
    for m, (x, y, z), (ax, ay, az) in zip(masses, positions, accelerations, strict=True):
        px = m * (gx - ax)
        py = m * (gy - ay)
        pz = m * (gz - az)
        x = x - cx
        y = y - cy
        z = z - cz
        fx = fx + px
        fy = fy + py
        fz = fz + pz
        nx = nx + y * pz - z * py
        ny = ny + z * px - x * pz
        nz = nz + x * py - y * px
    return (cx, cy, cz), (fx, fy, fz), (nx, ny, nz)
