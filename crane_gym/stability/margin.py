"""Force-Angle Stability Measure, Papadopoulos & Rey (model doc, section 3, [2.1]-[2.10]).

For tip-over axis i, the edge from support point P_i to P_{i+1} with unit direction
a_i, the doc projects the net force and moment onto the plane normal to the axis,
replaces the moment by an equivalent couple [2.7]-[2.8] and takes the signed angle
between the effective force f*_i and the axis normal l_i [2.9]-[2.10]. With
d_i = P_{i+1} - P_c those steps reduce exactly to

    l_i . f*_i            = d_i . f_r - (a_i . d_i)(a_i . f_r)
    -(l_i x f*_i) . a_i   = a_i . (f_r x d_i + n_r)           (times |l_i| |f*_i| > 0)

(l_i is normal to a_i, and l_i x (l_i x n_i) = -|l_i|^2 n_i), so

    theta_i = atan2(a_i . (f_r x d_i + n_r), d_i . f_r - (a_i . d_i)(a_i . f_r)),

which carries the sign sigma_i of [2.10] and stays accurate near zero where arccos
does not. The numerator is the tipping moment about the axis; the margin
theta* = min_i theta_i. ``tests/stability/test_margin.py`` checks this against a
literal step-by-step transcription of [2.4]-[2.10].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.stability.geometry import Vec3

#: One tip-over axis: unit direction a_i and the point P_{i+1} on it.
Axis = tuple[Vec3, Vec3]


@dataclass(frozen=True)
class MarginResult:
    """``margin`` theta* [rad]; ``axis_angles`` theta_i (last dimension: axis);
    ``critical_axis``: index i of the minimum (axis i joins support points i and i+1)."""

    margin: Any
    axis_angles: Any
    critical_axis: Any


def tip_over_axes(support: Sequence[Vec3], xp: ModuleType = math) -> tuple[Axis, ...]:
    """Edges of a convex support polygon given clockwise from above [2.1]-[2.3]."""
    axes = []
    n = len(support)
    for i in range(n):
        p, q = support[i], support[(i + 1) % n]
        e = (q[0] - p[0], q[1] - p[1], q[2] - p[2])
        norm = xp.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
        axes.append(((e[0] / norm, e[1] / norm, e[2] / norm), q))
    return tuple(axes)


def axis_terms(axes: Sequence[Axis], p_c: Vec3, f_r: Vec3, n_r: Vec3) -> list[tuple[Any, Any]]:
    """(numerator, denominator) of theta_i's atan2 for every axis (module docstring): the
    numerator is the moment [N m] that holds the crane against tipping about the axis."""
    cx, cy, cz = p_c
    fx, fy, fz = f_r
    nx, ny, nz = n_r
    terms = []
    for (ax, ay, az), (qx, qy, qz) in axes:
        dx = qx - cx
        dy = qy - cy
        dz = qz - cz
        num = ax * (fy * dz - fz * dy + nx) + ay * (fz * dx - fx * dz + ny) + az * (fx * dy - fy * dx + nz)
        den = dx * fx + dy * fy + dz * fz - (ax * dx + ay * dy + az * dz) * (ax * fx + ay * fy + az * fz)
        terms.append((num, den))
    return terms


def axis_angles(axes: Sequence[Axis], p_c: Vec3, f_r: Vec3, n_r: Vec3, xp: ModuleType = math) -> list[Any]:
    """theta_i for every axis (module docstring); components float or arrays."""
    atan2 = xp.atan2
    return [atan2(num, den) for num, den in axis_terms(axes, p_c, f_r, n_r)]


def reduce_angles(angles: list[Any], xp: ModuleType = math) -> MarginResult:
    """Margin and critical axis from per-axis angles (floats or arrays)."""
    if xp is math:
        margin = min(angles)
        return MarginResult(margin, tuple(angles), angles.index(margin))
    stacked = np.stack(np.broadcast_arrays(*angles), axis=-1)
    return MarginResult(stacked.min(axis=-1), stacked, stacked.argmin(axis=-1))


def check_support_polygon(support: np.ndarray) -> None:
    """Raise ValueError unless ``support`` (..., n, 3) is a finite convex polygon,
    clockwise seen from above, with n >= 3."""
    if support.ndim < 2 or support.shape[-1] != 3 or support.shape[-2] < 3:
        raise UserError(f"support: expected shape (..., n >= 3, 3), got {support.shape}")
    if not np.all(np.isfinite(support)):
        raise UserError("support: points must be finite")
    edge = np.roll(support, -1, axis=-2) - support
    turn = edge[..., 0] * np.roll(edge, -1, axis=-2)[..., 1] - edge[..., 1] * np.roll(edge, -1, axis=-2)[..., 0]
    if not np.all(turn < 0.0):
        raise UserError("support: points must form a convex polygon ordered clockwise seen from above")


def force_angle_margin(support: Any, p_c: Any, f_r: Any, n_r: Any = None) -> MarginResult:
    """Force-angle margin for arrays: ``support`` (..., n, 3), ``p_c``, ``f_r``,
    ``n_r`` (..., 3); leading dimensions broadcast. ``n_r`` defaults to zero."""
    support = np.asarray(support, dtype=float)
    check_support_polygon(support)
    p_c = np.asarray(p_c, dtype=float)
    f_r = np.asarray(f_r, dtype=float)
    n_r = np.zeros(3) if n_r is None else np.asarray(n_r, dtype=float)
    for name, v in (("p_c", p_c), ("f_r", f_r), ("n_r", n_r)):
        if v.shape[-1:] != (3,):
            raise UserError(f"{name}: expected shape (..., 3), got {v.shape}")
    points = [tuple(support[..., i, k] for k in range(3)) for i in range(support.shape[-2])]
    axes = tip_over_axes(points, np)
    comps = [tuple(v[..., k] for k in range(3)) for v in (p_c, f_r, n_r)]
    return reduce_angles(axis_angles(axes, *comps, xp=np), np)
