"""The reduced-order crane (model doc, section 8), batched over N cranes, numpy only.

Per physics substep of ``limits.dt`` (the simulation's 1/240 s by default):

1. the specified motion advances exactly as in the PyBullet sim (:meth:`Drive.advance`,
   [5.1]): base x, y, psi, v, gamma; slew beta; luff alpha, with their limits;
2. every ``swing_stride`` substeps (2: 120 Hz, at a command change always, as the
   control step has an even number of substeps), the boom tip's inertial acceleration
   from the rigid-body kinematics (:func:`point_acceleration`, :func:`boom_point_motion`)
   drives the nonlinear pendulum (:class:`Pendulum`, one RK4 step over the stride, world
   frame), and the D'Alembert wrench below is evaluated and held over the stride (the
   swing modes are 0.5-2 Hz, the tyre springs' 25 Hz: the springs need the 240 Hz
   step, the swing does not);
3. the D'Alembert net wrench of every body (cart and boom from the kinematics, the
   cable masses from the cable tensions) gives the force-angle terms about each support
   edge (``stability.margin.axis_terms``: the analytic margin of the observation) and
   the wheel loads, in one of two ways:

   * ``tyre_springs=True`` (default): the cart's heave z, pitch and roll on its four
     push-only spring-dampers (stiff, damp), linearized in the small tilt and
     integrated implicitly (Bullet's soft-contact form, see ``_spring_substep``):
     M q'' = Q_ext + Q_wheels, q = (z, pitch, roll), M the mass matrix of cart and boom
     about the ground origin (point masses plus the cart plate's and the boom rod's
     rotational inertia), Q_ext = (f_z, M_y, M_x) of the wrench's moment M about the
     ground origin, wheel i at (x_i, y_i) lowered by u_i = z - x_i pitch + y_i roll and
     loaded with N_i = max(0, -k u_i - c u_i') while u_i < 0 (doc s. 6);
   * ``tyre_springs=False``: quasi-static, the four-equal-spring split
     F_i = -f_z / 4 + x_i M_y / l_c^2 - y_i M_x / b_c^2 (doc s. 6), the cart level.

The *holding-load reserve* of support edge i is the load of the wheels off that edge
(quasi-static: the holding moment over the edge's span, as ``StabilityModel.holding_loads``).
**Bucking** at a substep: fewer than three loaded wheels (springs), or some edge's
reserve below zero (quasi-static): the cart pivots about an edge, the event the
PyBullet env calls bucking (doc s. 6). **Wheel lift**: exactly three loaded wheels
(quasi-static: a negative four-spring load) without bucking.

Beyond the stability model's point masses, the wheel loads include the boom's rotational
D'Alembert moment (:func:`boom_inertia_moment`, a thin rod), the cart's tilt in the
wrench's geometry (the bodies on the cart turn with it, the cable masses shift with the
tip: :func:`tilted`) and, in the tilt's mass matrix, the cable masses carried along the
rigid cable by the boom tip. Left out (what PyBullet has): the tilt's motion of the boom
tip in the pendulum's forcing and in the swing angles (millimetres, at the springs'
25 Hz), the hook's and the payload's rotational inertia, Bullet's contact and joint
solver.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from crane_gym.dynamics.drive import (
    Drive,
    DriveLimits,
    boom_inertia_moment,
    boom_point_motion,
    frame_motion,
    point_acceleration,
    point_velocity,
)
from crane_gym.dynamics.pendulum import Pendulum, Segment
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.stability.geometry import (
    Vec3,
    body_masses,
    boom_tip,
    configuration,
    support_polygon,
    swing_angles,
    unrotate_like_cable,
)
from crane_gym.stability.margin import axis_terms
from crane_gym.stability.model import StabilityModel
from crane_gym.stability.wrench import cross, net_wrench

_DRIVE_FIELDS = ("x", "y", "psi", "v", "gamma", "beta", "beta_dot", "alpha", "alpha_dot")
_ACCEL_FIELDS = ("v_dot", "gamma_dot", "beta_ddot", "alpha_ddot")


def rotate_z(v: Vec3, c: Any, s: Any) -> Vec3:
    """Rz(psi) v for c = cos psi, s = sin psi (base components to world; -s: back)."""
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def tilt_shift(r: Vec3, pitch: Any, roll: Any) -> Vec3:
    """Displacement theta x r of a point r of the cart frame when the cart pitches and
    rolls by small angles about the ground origin (theta = (roll, pitch, 0))."""
    return (pitch * r[2], -roll * r[2], roll * r[1] - pitch * r[0])


def tilted(r: Vec3, pitch: Any, roll: Any) -> Vec3:
    """r + :func:`tilt_shift`: where a point of the cart frame is on the tilted cart."""
    d = tilt_shift(r, pitch, roll)
    return (r[0] + d[0], r[1] + d[1], r[2] + d[2])


def on_tilted_cart(carried: Sequence[Vec3], tip: Vec3, hanging: Sequence[Vec3], pitch: Any, roll: Any) -> tuple:
    """Body positions on a tilted cart: the ``carried`` ones (cart, boom) turn with it,
    the ``hanging`` cable masses shift with the boom ``tip``."""
    shift = tilt_shift(tip, pitch, roll)
    moved = [(r[0] + shift[0], r[1] + shift[1], r[2] + shift[2]) for r in hanging]
    return (*(tilted(r, pitch, roll) for r in carried), *moved)


@dataclass(frozen=True)
class Loads:
    """Wheel loads of a batch of states."""

    wheel_forces: np.ndarray  #: (4, N) normal load per wheel w1..w4 [N], push-only
    reserves: np.ndarray  #: (4, N) holding-load reserve per support edge [N] (left, front, right, rear)
    margin: np.ndarray  #: (N,) analytic force-angle margin theta* [rad] with the D'Alembert forces


@dataclass(frozen=True)
class Readout:
    """What an env observes of the batch after a step (arrays of shape (N,))."""

    swing: tuple[Any, ...]  #: phi, theta, phi', theta' [, phi2, theta2, phi2', theta2'] (cart frame, doc s. 2)
    payload_position: Vec3  #: world [m]
    payload_velocity: Vec3  #: world [m/s]
    psi_dot: Any  #: heading rate [rad/s]
    loads: Loads


@dataclass(frozen=True)
class StepOutcome:
    """The worst over the substeps of one :meth:`ReducedCrane.step` (arrays of shape (N,))."""

    bucked: np.ndarray  #: bucking at some substep (module docstring)
    wheel_lift: np.ndarray  #: a wheel lift at some substep, and no bucking
    min_reserve: np.ndarray  #: lowest reserve over edges and substeps [N]


def far_wheel_reserves(forces: np.ndarray) -> np.ndarray:
    """(4, N) load of the wheels off each support edge (edge i joins wheels i and i + 1)."""
    total = forces.sum(axis=0)
    return total - forces - np.roll(forces, -1, axis=0)


class ReducedCrane:
    """N cranes with one parameter set; the state is arrays of shape (N,).

    >>> import numpy as np
    >>> from crane_gym import CraneParams
    >>> from crane_gym.dynamics import DriveLimits, ReducedCrane
    >>> lim = DriveLimits(1 / 240, 3.0, 1.2, 0.0, 1.4, 0.6, 0.5)
    >>> crane = ReducedCrane(CraneParams(), lim, steer_max=0.35, n=2)
    >>> crane.reset(np.arange(2), alpha=np.full(2, 0.5), beta=np.zeros(2), psi=np.zeros(2), payload_mass=np.ones(2))
    >>> out = crane.step(np.zeros((2, 4)), substeps=10)
    >>> bool(out.bucked.any()), round(float(crane.readout().loads.wheel_forces.sum(axis=0)[0]), 1)
    (False, 332.6)
    """

    def __init__(
        self,
        params: CraneParams,
        limits: DriveLimits,
        steer_max: float,
        n: int,
        tyre_springs: bool = True,
        swing_stride: int = 2,
    ) -> None:
        for name, value in (("n", n), ("swing_stride", swing_stride)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise UserError(f"{name}: expected a positive integer, got {value!r}")
        self.swing_stride = swing_stride
        self.params, self.limits, self.steer_max, self.n = params, limits, float(steer_max), n
        self.tyre_springs = bool(tyre_springs)
        self.stability = StabilityModel(params)
        g = self.stability.gravity
        self.pendulum = Pendulum((params.l1, params.l2) if params.is_double else (params.l,), g, params.m1)
        self.drive = Drive(**{k: np.zeros(n) for k in (*_DRIVE_FIELDS, *_ACCEL_FIELDS)})
        self.swing_state = self.pendulum.at_rest(n)  #: (6 S, N) cable directions and rates, world (``Pendulum``)
        self.payload_mass = np.ones(n)
        self.q = np.zeros((3, n))  #: heave [m], pitch, roll [rad] of the cart on its springs
        self.q_dot = np.zeros((3, n))
        self.wheel_forces = np.zeros((4, n))  #: of the last substep (springs)
        self._u = np.zeros((4, n))  # wheel lowering of the current tilt (negative: in contact)
        support = self.stability.support
        self._wx = np.array([w[0] for w in support])[:, None]
        self._wy = np.array([w[1] for w in support])[:, None]
        self._jacobian = np.stack([np.ones(4), -self._wx[:, 0], self._wy[:, 0]], axis=1)  #: rows J_i = du_i/dq
        j0, j1, j2 = self._jacobian.T
        self._outer = np.stack([j0 * j0, j0 * j1, j0 * j2, j1 * j1, j1 * j2, j2 * j2])  # S = outer @ contact

    # ------------------------------------------------------------------ state
    def reset(self, idx: np.ndarray, alpha: Any, beta: Any, psi: Any, payload_mass: Any) -> None:
        """Put cranes ``idx`` at rest at the origin with luff ``alpha``, slew ``beta``,
        heading ``psi`` [rad], payload ``payload_mass`` [kg], the cable hanging still and
        the cart where its springs carry it."""
        idx = np.atleast_1d(np.asarray(idx))
        d = self.drive
        for name in (*_DRIVE_FIELDS, *_ACCEL_FIELDS):
            getattr(d, name)[idx] = 0.0
        d.alpha[idx], d.beta[idx], d.psi[idx] = alpha, beta, psi
        self.payload_mass[idx] = payload_mass
        self.swing_state[:, idx] = self.pendulum.at_rest(len(idx))
        if self.tyre_springs:
            self._rest_on_springs(idx)  # quasi-static: the cart stays level (q = 0)

    def _rest_on_springs(self, idx: np.ndarray) -> None:
        """Heave, pitch and roll of cranes ``idx`` (at rest) where the push-only springs
        carry them: the plane through the loaded wheels' compressions (as the sim's reset)."""
        p, d = self.params, self.drive
        config = configuration(p, d.alpha[idx], d.beta[idx], xp=np)
        masses = body_masses(p, self.payload_mass[idx])
        self.q[:, idx] = 0.0
        for _ in range(2):  # level, then once more on the tilt found (it moves the centre of mass)
            bodies = on_tilted_cart(
                config.positions[:2], config.tip, config.positions[2:], self.q[1, idx], self.q[2, idx]
            )
            p_c, f_r, _ = net_wrench(masses, bodies, self.stability.gravity)
            m_o = cross(p_c, f_r)  # at rest n_r = 0
            forces = wheel_forces_push_only(self._split(np.stack([f_r[2], m_o[1], m_o[0]])), p)
            for col, j in enumerate(idx):
                on = forces[:, col] > 0.0
                self.q[:, j] = np.linalg.lstsq(self._jacobian[on], -forces[on, col] / p.stiff, rcond=None)[0]
        self.q_dot[:, idx] = 0.0
        self.wheel_forces[:, idx] = forces
        self._u = self._lowering(self.q)

    # ------------------------------------------------------------------ dynamics
    def _kinematics(self) -> tuple[Any, ...]:
        """Base frame: boom centre of mass and tip positions, the tip's velocity relative
        to the base, the inertial accelerations of cart, boom centre of mass and tip, and
        the base frame's :class:`FrameMotion`."""
        p, d, l_c = self.params, self.drive, self.params.l_c
        boom, tip = boom_tip(p, d.alpha, d.beta, np)
        (v_com, a_com), (v_tip, a_tip) = boom_point_motion(d, p, (p.l_bcom, p.l_b), np)
        frame = frame_motion(d, l_c, np)
        a_cart = point_acceleration(d, l_c, (p.l_com, p.b_com, 2 * p.r), xp=np, frame=frame)
        a_boom = point_acceleration(d, l_c, boom, v_com, a_com, np, frame)
        return boom, tip, v_tip, a_cart, a_boom, point_acceleration(d, l_c, tip, v_tip, a_tip, np, frame), frame

    def _base_segments(self, c: Any, s: Any) -> list[Segment]:
        return [(rotate_z(e, c, -s), rotate_z(e_dot, c, -s)) for e, e_dot in self.pendulum.segments(self.swing_state)]

    def _wrench(
        self, kin: tuple[Vec3, ...], c: Any, s: Any, terms: bool = True
    ) -> tuple[list[tuple[Any, Any]] | None, np.ndarray]:
        """Force-angle terms per edge (if ``terms``) and Q_ext = (f_z, M_y, M_x) (module
        docstring) of the D'Alembert wrench of every body, base frame."""
        p = self.params
        boom, tip, _, a_cart, a_boom, a_tip, _ = kin
        segs = self._base_segments(c, s)
        positions, top = [], tip
        for (e, _), length in zip(segs, self.pendulum.lengths, strict=True):
            top = (top[0] + length * e[0], top[1] + length * e[1], top[2] + length * e[2])
            positions.append(top)
        cable = self.pendulum.masses_accelerations(a_tip, segs, self.payload_mass)
        masses = body_masses(p, self.payload_mass)
        cart = (p.l_com, p.b_com, 2 * p.r)
        bodies = on_tilted_cart((cart, boom), tip, positions, self.q[1], self.q[2])
        p_c, f_r, n_r = net_wrench(masses, bodies, self.stability.gravity, (a_cart, a_boom, *cable))
        m_o = cross(p_c, f_r)
        spin = boom_inertia_moment(self.drive, p, kin[6], np)  # not in the stability model's point masses
        m_o = (m_o[0] + spin[0], m_o[1] + spin[1], m_o[2])
        q_ext = np.stack([f_r[2], n_r[1] + m_o[1], n_r[0] + m_o[0]])
        return (axis_terms(self.stability.axes, p_c, f_r, n_r) if terms else None), q_ext

    def _split(self, q_ext: np.ndarray) -> np.ndarray:
        """(4, N) four-equal-spring split of the wrench (module docstring; may be negative)."""
        p = self.params
        return -q_ext[0] / 4.0 + self._wx * q_ext[1] / p.l_c**2 - self._wy * q_ext[2] / p.b_c**2

    def _mass_matrix(self) -> np.ndarray:
        """(6, N) mass matrix M of cart and boom for q = (z, pitch, roll) (module
        docstring), as its entries (00, 01, 02, 11, 12, 22)."""
        p, d = self.params, self.drive
        boom, _ = boom_tip(p, d.alpha, d.beta, np)
        m = np.zeros((6, self.n))
        for mass, (x, y, z) in ((p.m_c, (p.l_com, p.b_com, 2 * p.r)), (p.m_b, boom)):
            for k, entry in enumerate((1.0, -x, y, z * z + x * x, -x * y, z * z + y * y)):
                m[k] += mass * entry
        rod = p.m_b * p.l_b**2 / 12.0
        ux, uy = np.cos(d.alpha) * np.cos(d.beta), np.cos(d.alpha) * np.sin(d.beta)
        m[3] += p.m_c * p.l_c**2 / 12.0 + rod * (1.0 - uy * uy)
        m[4] += -rod * ux * uy
        m[5] += p.m_c * p.b_c**2 / 12.0 + rod * (1.0 - ux * ux)
        # the cable masses move with the tip along the (rigid) cable: m_cable j j^T, j = J_tip^T e
        _, (tx, ty, tz) = boom_tip(p, d.alpha, d.beta, np)
        c, s = np.cos(d.psi), np.sin(d.psi)
        ex, ey, ez = rotate_z(self.pendulum.segments(self.swing_state)[0][0], c, -s)
        j = (ez, ex * tz - ez * tx, -ey * tz + ez * ty)
        carried = self.payload_mass + (p.m1 if p.is_double else 0.0)
        for k, (a, b) in enumerate(((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
            m[k] += carried * j[a] * j[b]
        return m

    def _lowering(self, q: np.ndarray) -> np.ndarray:
        """(4, N) u_i = z - x_i pitch + y_i roll of each wheel for q (or its rate for q')."""
        return q[0] - self._wx * q[1] + self._wy * q[2]

    def _spring_substep(self, q_ext: np.ndarray, mass: np.ndarray, h: float) -> np.ndarray:
        """One implicit Euler step of the tilt on the springs of the wheels in contact
        (the spring-damper form Bullet's soft contact takes, ERP/CFM): with
        S = sum over loaded wheels of J_i J_i^T, J_i = (1, -x_i, y_i),
        (M + (h c + h^2 k) S) q'_new = M q' + h (Q_ext - k S q), q_new = q + h q'_new
        (3 x 3 symmetric, solved in closed form). Returns the wheel loads
        N_i = max(0, -k u_i - c u_i') of the new state."""
        p, q, v = self.params, self.q, self.q_dot
        contact = (self._u < 0.0).astype(float)  # the wheels down at the step's start
        s00, s01, s02, s11, s12, s22 = np.einsum("ki,in->kn", self._outer, contact)
        m00, m01, m02, m11, m12, m22 = mass
        r0 = m00 * v[0] + m01 * v[1] + m02 * v[2]
        r1 = m01 * v[0] + m11 * v[1] + m12 * v[2]
        r2 = m02 * v[0] + m12 * v[1] + m22 * v[2]
        k_h = h * p.stiff
        r0 = r0 + h * q_ext[0] - k_h * (s00 * q[0] + s01 * q[1] + s02 * q[2])
        r1 = r1 + h * q_ext[1] - k_h * (s01 * q[0] + s11 * q[1] + s12 * q[2])
        r2 = r2 + h * q_ext[2] - k_h * (s02 * q[0] + s12 * q[1] + s22 * q[2])
        f = h * p.damp + h * k_h
        a00, a01, a02, a11, a12, a22 = (
            m00 + f * s00,
            m01 + f * s01,
            m02 + f * s02,
            m11 + f * s11,
            m12 + f * s12,
            m22 + f * s22,
        )
        c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
        c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
        det = a00 * c00 + a01 * c01 + a02 * c02
        v = (
            np.stack([c00 * r0 + c01 * r1 + c02 * r2, c01 * r0 + c11 * r1 + c12 * r2, c02 * r0 + c12 * r1 + c22 * r2])
            / det
        )
        self.q_dot, self.q = v, q + h * v
        u = self._u = self._lowering(self.q)
        return np.where(u < 0.0, np.maximum(-p.stiff * u - p.damp * self._lowering(v), 0.0), 0.0)

    def step(self, accelerations: np.ndarray, substeps: int) -> StepOutcome:
        """Advance every crane ``substeps`` substeps under commanded accelerations
        (N, 4): v' [m/s^2], gamma' [rad/s], beta'' [rad/s^2], alpha'' [rad/s^2], held."""
        cmd = tuple(np.asarray(accelerations, dtype=float).T)
        d, lim, h = self.drive, self.limits, self.limits.dt
        lowest = np.full(self.n, np.inf)
        least_wheels = np.full(self.n, 4)
        mass = self._mass_matrix() if self.tyre_springs else None
        stride = self.swing_stride
        for k in range(substeps):
            d.advance(cmd, lim, self.steer_max, self.params.l_c, np)
            if k % stride == 0:  # the swing and the wrench, held over ``stride`` substeps
                kin = self._kinematics()
                c, s = np.cos(d.psi), np.sin(d.psi)
                span = min(stride, substeps - k) * h
                self.swing_state = self.pendulum.step(self.swing_state, rotate_z(kin[5], c, s), self.payload_mass, span)
                _, q_ext = self._wrench(kin, c, s, terms=False)
            if mass is not None:
                forces = self.wheel_forces = self._spring_substep(q_ext, mass, h)
                least_wheels = np.minimum(least_wheels, np.count_nonzero(forces > 0.0, axis=0))
            else:
                forces = self._split(q_ext)
                least_wheels = np.minimum(least_wheels, np.where(forces.min(axis=0) < 0.0, 3, 4))
            reserves = far_wheel_reserves(forces)
            lowest = np.minimum(lowest, reserves.min(axis=0))
        broken = ~(np.isfinite(self.swing_state).all(axis=0) & np.isfinite(self.q).all(axis=0))
        if broken.any():
            k = int(np.argmax(broken))
            raise FloatingPointError(
                f"reduced model blew up in crane {k} (swing or tilt not finite); a smaller swing_stride integrates it finer"
            )
        bucked = least_wheels < 3 if mass is not None else lowest < 0.0
        return StepOutcome(bucked, (least_wheels == 3) & ~bucked, lowest)

    # ------------------------------------------------------------------ readout
    def readout(self) -> Readout:
        """Swing angles and rates relative to the cart (doc s. 2), payload motion (world)
        and the loads of the current state."""
        p, d = self.params, self.drive
        c, s = np.cos(d.psi), np.sin(d.psi)
        kin = self._kinematics()
        tip, v_tip_rel = kin[1], kin[2]
        w = d.yaw_rate(p.l_c, np)
        segs = self._base_segments(c, s)
        rates = [(e_dot[0] + w * e[1], e_dot[1] - w * e[0], e_dot[2]) for e, e_dot in segs]  # e' - psi' z x e
        phi, theta, phi_dot, theta_dot = swing_angles(segs[0][0], rates[0], np)
        swing = [phi, theta, phi_dot, theta_dot]
        if p.is_double:
            w1 = (theta_dot * np.cos(phi), -phi_dot, theta_dot * np.sin(phi))  # of Ry(-phi) Rx(theta)
            turn = cross(w1, segs[1][0])
            rel = unrotate_like_cable(segs[1][0], phi, theta, np)
            rel_dot = unrotate_like_cable(tuple(rates[1][k] - turn[k] for k in range(3)), phi, theta, np)
            swing += list(swing_angles(rel, rel_dot, np))
        tip_w = rotate_z(tip, c, s)
        v_tip_w = rotate_z(point_velocity(d, p.l_c, tip, v_tip_rel, np), c, s)
        pos = [d.x + tip_w[0], d.y + tip_w[1], tip_w[2]]
        vel = list(v_tip_w)
        for (e, e_dot), length in zip(self.pendulum.segments(self.swing_state), self.pendulum.lengths, strict=True):
            pos = [pos[k] + length * e[k] for k in range(3)]
            vel = [vel[k] + length * e_dot[k] for k in range(3)]
        terms, q_ext = self._wrench(kin, c, s)
        margin = np.min([np.arctan2(num, den) for num, den in terms], axis=0)
        forces = self.wheel_forces if self.tyre_springs else wheel_forces_push_only(self._split(q_ext), p)
        reserves = (
            far_wheel_reserves(self.wheel_forces) if self.tyre_springs else far_wheel_reserves(self._split(q_ext))
        )
        return Readout(tuple(swing), tuple(pos), tuple(vel), w, Loads(forces, reserves, margin))


def wheel_forces_push_only(split: np.ndarray, params: CraneParams) -> np.ndarray:
    """(4, N) wheel loads [N] from the four-spring ``split`` (4, N): where one load is
    negative that wheel is lifted and the other three carry the statically determinate
    split (doc s. 6); loads still negative after that (bucking) are set to zero."""
    f = split.T.copy()
    low = np.argmin(f, axis=1)
    rows = np.flatnonzero(f[np.arange(len(f)), low] < 0.0)
    xs, ys = (np.array(c) for c in zip(*(w[:2] for w in support_polygon(params)), strict=True))
    for r in rows:
        on = [i for i in range(4) if i != low[r]]
        moments = np.array([f[r].sum(), (f[r] * ys).sum(), (f[r] * xs).sum()])  # what the split carries
        f[r] = 0.0
        f[r, on] = np.linalg.solve(np.array([[1.0] * 3, ys[on], xs[on]]), moments)
    return np.maximum(f, 0.0).T
