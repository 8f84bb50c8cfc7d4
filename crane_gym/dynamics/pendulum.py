"""The driven spherical pendulum without angles (model doc, section 8), batched.

Each cable segment is a unit vector e from its top to its bottom and its rate e',
components in an inertial frame (the world). The top of the cable, the boom tip P,
moves with a given acceleration a_P. The payload's acceleration comes from the cable
tension of ``stability/cable.py`` (one implementation for the stability model's
D'Alembert forces and for the integration); then e'' = (a_payload - a_P) / l, which is
the doc's e'' = [(g - a_P) - ((g - a_P) . e) e] / l - |e'|^2 e. No angle enters, so no
swing is singular, and nothing is linearized.

Integrator: classical fixed-step Runge-Kutta 4 with the tip acceleration held over the
step (the driven motion's accelerations are piecewise constant per physics step, as in
the simulation), then e is projected back onto the unit sphere and e' onto its tangent
plane. RK4 and not a symplectic scheme: the projection breaks symplecticity anyway,
and at the step used (the simulation's 1/240 s: w h of a few hundredths for the swing
modes) RK4's local error is of order (w h)^5, so its energy drift stays far under what
the agreement with PyBullet can resolve (``tests/dynamics`` checks the energy and the
period against the closed form).

Vectors are tuples of three numpy arrays (``stability.geometry.Vec3``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from crane_gym.errors import UserError
from crane_gym.stability.cable import double_from_tension, single_from_tension
from crane_gym.stability.geometry import Vec3

#: A cable segment's state: unit direction e (top to bottom) and its rate e'.
Segment = tuple[Vec3, Vec3]


def dot(a: Vec3, b: Vec3) -> Any:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def single_accelerations(gravity: Vec3, a_tip: Vec3, l: float, e: Vec3, e_dot: Vec3) -> tuple[Vec3, Vec3]:
    """Payload acceleration (tension of ``stability/cable.py``) and e'' of a single pendulum."""
    a_p = single_from_tension(gravity, a_tip, e, l * dot(e_dot, e_dot))
    return a_p, tuple((a_p[k] - a_tip[k]) / l for k in range(3))


def double_accelerations(
    gravity: Vec3, a_tip: Vec3, l1: float, l2: float, m1: float, m2: Any, segments: Sequence[Segment]
) -> tuple[Vec3, Vec3, Vec3, Vec3]:
    """Hook and payload accelerations and e1'', e2'' of a double pendulum (doc s. 8)."""
    (e1, e1_dot), (e2, e2_dot) = segments
    a_h, a_p = double_from_tension(gravity, a_tip, e1, e2, l1 * dot(e1_dot, e1_dot), l2 * dot(e2_dot, e2_dot), m1, m2)
    e1_ddot = tuple((a_h[k] - a_tip[k]) / l1 for k in range(3))
    e2_ddot = tuple((a_p[k] - a_h[k]) / l2 for k in range(3))
    return a_h, a_p, e1_ddot, e2_ddot


class Pendulum:
    """Single (``lengths=(l,)``) or double (``(l1, l2)``, hook mass ``m1``) pendulum
    hanging from an accelerating tip, under ``gravity`` (a Vec3 of floats).

    The state of N pendulums is one array of shape (6 S, N) for S segments, top down:
    rows (e_x, e_y, e_z, e'_x, e'_y, e'_z) per segment (world frame), so that a step of
    the integrator is a few whole-array operations."""

    def __init__(self, lengths: Sequence[float], gravity: Vec3, m1: float = 0.0) -> None:
        if len(lengths) not in (1, 2):
            raise UserError(f"lengths: one (single) or two (double) segments, got {len(lengths)}")
        self.lengths = tuple(float(x) for x in lengths)
        self.gravity = gravity
        self.m1 = m1

    @property
    def is_double(self) -> bool:
        return len(self.lengths) == 2

    def at_rest(self, n: int) -> np.ndarray:
        """(6 S, n) state of n pendulums hanging still."""
        y = np.zeros((6 * len(self.lengths), n))
        y[2::6] = -1.0
        return y

    @staticmethod
    def segments(y: np.ndarray) -> list[Segment]:
        """The state as (e, e') per segment (views)."""
        return [(y[k : k + 3], y[k + 3 : k + 6]) for k in range(0, len(y), 6)]

    def masses_accelerations(self, a_tip: Vec3, segments: Sequence[Segment], m_p: Any) -> tuple[Vec3, ...]:
        """Accelerations of the cable masses, top down (hook, payload or payload)."""
        if self.is_double:
            return double_accelerations(self.gravity, a_tip, *self.lengths, self.m1, m_p, segments)[:2]
        return single_accelerations(self.gravity, a_tip, self.lengths[0], *segments[0])[:1]

    def rates(self, y: np.ndarray, a_tip: Vec3, m_p: Any) -> np.ndarray:
        """d/dt of the state (6 S, N) under the tip acceleration ``a_tip``."""
        segs = self.segments(y)
        if self.is_double:
            _, _, dd1, dd2 = double_accelerations(self.gravity, a_tip, *self.lengths, self.m1, m_p, segs)
            return np.concatenate([segs[0][1], np.stack(dd1), segs[1][1], np.stack(dd2)])
        _, dd = single_accelerations(self.gravity, a_tip, self.lengths[0], *segs[0])
        return np.concatenate([segs[0][1], np.stack(dd)])

    def step(self, y: np.ndarray, a_tip: Vec3, m_p: Any, h: float) -> np.ndarray:
        """One RK4 step of ``h`` seconds with ``a_tip`` held, then the projection."""
        k1 = self.rates(y, a_tip, m_p)
        k2 = self.rates(y + (0.5 * h) * k1, a_tip, m_p)
        k3 = self.rates(y + (0.5 * h) * k2, a_tip, m_p)
        k4 = self.rates(y + h * k3, a_tip, m_p)
        y = y + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
        for e, e_dot in self.segments(y):  # back onto the sphere and its tangent plane, in place
            e /= np.sqrt((e * e).sum(axis=0))
            e_dot -= (e * e_dot).sum(axis=0) * e
        return y


def energy(
    segments: Sequence[Segment],
    lengths: Sequence[float],
    masses: Sequence[Any],
    g: float,
    tip_velocity: Vec3 = (0, 0, 0),
) -> Any:
    """Kinetic plus potential energy [J] of the cable masses, tip at height 0 moving with
    ``tip_velocity`` (for the conservation check: constant when the tip is at rest)."""
    pos = [0.0, 0.0, 0.0]
    vel = list(tip_velocity)
    total = 0.0
    for (e, e_dot), length, m in zip(segments, lengths, masses, strict=True):
        pos = [pos[k] + length * e[k] for k in range(3)]
        vel = [vel[k] + length * e_dot[k] for k in range(3)]
        total = total + m * (0.5 * (vel[0] ** 2 + vel[1] ** 2 + vel[2] ** 2) + g * pos[2])
    return total
