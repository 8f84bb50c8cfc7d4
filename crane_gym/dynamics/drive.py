"""The specified (driven) motion: base kinematics [5.1], slew and luff, with limits.

One implementation for the PyBullet sim (plain floats, one crane), the reduced-order
model and the shield (numpy arrays, a batch): every function takes ``xp`` (``math`` or
``numpy``) and uses only arithmetic, ``xp`` functions and min/max (numpy's for arrays).

The base frame is level, turned by the heading psi, with its origin on the ground under
the cart centre; the reference speed v and steering angle gamma are those of the front
axle in [5.1]: d/dt (x_F, y_F, psi) = (v cos(psi + gamma), v sin(psi + gamma), v sin(gamma) / l_c).
The cart centre, l_c / 2 behind the front axle, then moves with
v_C = (v cos gamma, v sin(gamma) / 2) in the base frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any, NamedTuple, Protocol

import numpy as np

from crane_gym.params import CraneParams
from crane_gym.stability.geometry import Vec3


class MotionLimits(Protocol):
    """What :meth:`Drive.advance` reads: the step and the saturations of the driven
    motion (``sim.SimConfig`` has them; so does :class:`DriveLimits`)."""

    dt: float  #: integration step [s]
    speed_max: float  #: |v| [m/s]
    slew_rate_max: float  #: |beta'| [rad/s]
    luff_min: float  #: [rad]
    luff_max: float  #: [rad]
    luff_rate_max: float  #: |alpha'| [rad/s]
    luff_accel_max: float  #: braking at the ends of the luff range [rad/s^2]


@dataclass(frozen=True)
class DriveLimits:
    """A plain :class:`MotionLimits` (the reduced-order model's; SI units, rad)."""

    dt: float
    speed_max: float
    slew_rate_max: float
    luff_min: float
    luff_max: float
    luff_rate_max: float
    luff_accel_max: float


class Command(NamedTuple):
    """Commanded accelerations, held over a control step."""

    accel: float  #: front-axle acceleration v' [m/s^2]
    steer_rate: float  #: steering rate gamma' [rad/s]
    slew_accel: float  #: beta'' [rad/s^2]
    luff_accel: float  #: alpha'' [rad/s^2]


ZERO_COMMAND = Command(0.0, 0.0, 0.0, 0.0)


@dataclass(slots=True)
class Drive:
    """Integrated specified motion and the accelerations applied in the last step."""

    x: float = 0.0  #: cart centre [m], world
    y: float = 0.0
    psi: float = 0.0  #: heading [rad]
    v: float = 0.0  #: front-axle speed [m/s]
    gamma: float = 0.0  #: steering angle [rad]
    beta: float = 0.0  #: slew angle [rad]
    beta_dot: float = 0.0
    alpha: float = 0.0  #: luff angle [rad]
    alpha_dot: float = 0.0
    v_dot: float = 0.0  #: applied accelerations (after the limits)
    gamma_dot: float = 0.0
    beta_ddot: float = 0.0
    alpha_ddot: float = 0.0

    def advance(
        self, cmd: Command | tuple[Any, Any, Any, Any], cfg: MotionLimits, steer_max: float, l_c: float, xp=math
    ) -> tuple[Any, Any, Any]:
        """One semi-implicit Euler step of ``cfg.dt`` under ``cmd`` with the limits; returns
        the world velocity (x', y', psi') of the cart centre it moved with (the motor targets).
        With ``xp=numpy`` the fields and ``cmd`` may be arrays of one shape (a batch)."""
        dt = cfg.dt
        accel, steer_rate, slew_accel, luff_accel = cmd
        lo, hi = (max, min) if xp is math else (np.maximum, np.minimum)  # builtins on the sim's float path
        v = hi(lo(self.v + accel * dt, -cfg.speed_max), cfg.speed_max)
        gamma = hi(lo(self.gamma + steer_rate * dt, -steer_max), steer_max)
        beta_dot = hi(lo(self.beta_dot + slew_accel * dt, -cfg.slew_rate_max), cfg.slew_rate_max)
        brake_up = xp.sqrt(2.0 * cfg.luff_accel_max * lo(cfg.luff_max - self.alpha, 0.0))
        brake_down = xp.sqrt(2.0 * cfg.luff_accel_max * lo(self.alpha - cfg.luff_min, 0.0))
        alpha_dot = self.alpha_dot + luff_accel * dt
        alpha_dot = hi(hi(lo(lo(alpha_dot, -cfg.luff_rate_max), -brake_down), cfg.luff_rate_max), brake_up)
        alpha = self.alpha + alpha_dot * dt
        if xp is math:
            if not cfg.luff_min <= alpha <= cfg.luff_max:  # the last bit of braking: stop on the limit
                alpha, alpha_dot = min(max(alpha, cfg.luff_min), cfg.luff_max), 0.0
        else:
            outside = (alpha < cfg.luff_min) | (alpha > cfg.luff_max)
            alpha, alpha_dot = hi(lo(alpha, cfg.luff_min), cfg.luff_max), np.where(outside, 0.0, alpha_dot)
        self.v_dot, self.gamma_dot = (v - self.v) / dt, (gamma - self.gamma) / dt
        self.beta_ddot, self.alpha_ddot = (beta_dot - self.beta_dot) / dt, (alpha_dot - self.alpha_dot) / dt
        self.v, self.gamma, self.beta_dot, self.alpha_dot, self.alpha = v, gamma, beta_dot, alpha_dot, alpha
        sg = xp.sin(gamma)
        bx, by = v * xp.cos(gamma), 0.5 * v * sg  # centre_velocity_base, sharing sin(gamma)
        c, s = xp.cos(self.psi), xp.sin(self.psi)
        vx, vy, psi_dot = c * bx - s * by, s * bx + c * by, v * sg / l_c
        self.x += vx * dt
        self.y += vy * dt
        self.psi += psi_dot * dt
        self.beta += beta_dot * dt
        return vx, vy, psi_dot

    def yaw_rate(self, l_c: float, xp: ModuleType = math) -> Any:
        return self.v * xp.sin(self.gamma) / l_c

    def centre_velocity_base(self, xp: ModuleType = math) -> tuple[Any, Any]:
        return self.v * xp.cos(self.gamma), 0.5 * self.v * xp.sin(self.gamma)

    def centre_velocity_world(self, xp: ModuleType = math) -> tuple[Any, Any]:
        bx, by = self.centre_velocity_base(xp)
        c, s = xp.cos(self.psi), xp.sin(self.psi)
        return c * bx - s * by, s * bx + c * by


def point_velocity(drive: Drive, l_c: float, r: Vec3, r_dot: Vec3 = (0.0, 0.0, 0.0), xp: ModuleType = math) -> Vec3:
    """Inertial velocity, in base-frame components, of a point at ``r`` moving relative
    to the base frame with ``r_dot``: v = v_O + psi' z x r + r' (v_O from [5.1])."""
    vx, vy = drive.centre_velocity_base(xp)
    w = drive.yaw_rate(l_c, xp)
    return (vx - w * r[1] + r_dot[0], vy + w * r[0] + r_dot[1], r_dot[2])


class FrameMotion(NamedTuple):
    """Motion of the base frame's origin (the cart centre), base components: its
    acceleration (a_x, a_y) and the yaw rate psi' and acceleration psi''."""

    ax: Any
    ay: Any
    w: Any
    w_dot: Any


def frame_motion(drive: Drive, l_c: float, xp: ModuleType = math) -> FrameMotion:
    """:class:`FrameMotion` of the drive's state ([5.1] differentiated)."""
    d = drive
    cg, sg = xp.cos(d.gamma), xp.sin(d.gamma)
    vx, vy = d.v * cg, 0.5 * d.v * sg
    w = d.v * sg / l_c
    w_dot = (d.v_dot * sg + d.v * d.gamma_dot * cg) / l_c
    ax = d.v_dot * cg - d.v * d.gamma_dot * sg - w * vy
    ay = 0.5 * (d.v_dot * sg + d.v * d.gamma_dot * cg) + w * vx
    return FrameMotion(ax, ay, w, w_dot)


def point_acceleration(
    drive: Drive,
    l_c: float,
    r: Vec3,
    r_dot: Vec3 = (0.0, 0.0, 0.0),
    r_ddot: Vec3 = (0.0, 0.0, 0.0),
    xp: ModuleType = math,
    frame: FrameMotion | None = None,
) -> Vec3:
    """Inertial acceleration, in base-frame components, of a point at ``r`` moving
    relative to the base frame with ``r_dot``, ``r_ddot``:
    a = a_O + psi'' z x r + psi' z x (psi' z x r) + 2 psi' z x r' + r''
    (the drive's fields may be numpy arrays with ``xp=numpy``; ``frame``: the drive's
    :func:`frame_motion`, when already computed for another point)."""
    ax, ay, w, w_dot = frame or frame_motion(drive, l_c, xp)
    x, y, _ = r
    return (
        ax - w_dot * y - w * w * x - 2.0 * w * r_dot[1] + r_ddot[0],
        ay + w_dot * x - w * w * y + 2.0 * w * r_dot[0] + r_ddot[1],
        r_ddot[2],
    )


def boom_point_motion(
    drive: Drive, params: CraneParams, reaches: tuple[float, ...], xp: ModuleType = math
) -> list[tuple[Vec3, Vec3]]:
    """Relative velocity and acceleration (base frame) of the boom points at each reach
    L from the boom foot, r = B(beta) + L u(alpha, beta) (section 2), with the
    horizontal radius R = l_a2 + L cos(alpha) from the slew axis:

        r'  = L a' (-sa cb, -sa sb, ca) + R b' (-sb, cb, 0)
        r'' = -(L (a'' sa + a'^2 ca) + R b'^2) (cb, sb, 0) + (R b'' - 2 L sa a' b') (-sb, cb, 0)
              + L (a'' ca - a'^2 sa) z

    The drive's fields may be numpy arrays (``xp=numpy``) for a batch of motions.
    """
    d = drive
    ca, sa, cb, sb = xp.cos(d.alpha), xp.sin(d.alpha), xp.cos(d.beta), xp.sin(d.beta)
    a1, a2, b1, b2 = d.alpha_dot, d.alpha_ddot, d.beta_dot, d.beta_ddot
    out = []
    for reach in reaches:
        radius = params.l_a2 + reach * ca
        la, rb = reach * a1, radius * b1
        vel = (-la * sa * cb - rb * sb, -la * sa * sb + rb * cb, la * ca)
        inward = reach * (a2 * sa + a1 * a1 * ca) + rb * b1
        tangential = radius * b2 - 2.0 * la * sa * b1
        acc = (-inward * cb - tangential * sb, -inward * sb + tangential * cb, reach * (a2 * ca - a1 * a1 * sa))
        out.append((vel, acc))
    return out


def boom_inertia_moment(drive: Drive, params: CraneParams, frame: FrameMotion, xp: ModuleType = math) -> Vec3:
    """D'Alembert moment [N m] of the boom's rotational inertia, base components:
    -(I w' + w x I w) for the boom as a thin rod, I = (m_b l_b^2 / 12) (1 - u u^T), with
    angular velocity w = (psi' + beta') z + alpha' a about the luff axis
    a = (sin beta, -cos beta, 0) and w' = (psi'' + beta'') z + alpha'' a + alpha' (psi' + beta') z x a."""
    d = drive
    ca, sa, cb, sb = xp.cos(d.alpha), xp.sin(d.alpha), xp.cos(d.beta), xp.sin(d.beta)
    u = (ca * cb, ca * sb, sa)
    rod = params.m_b * params.l_b**2 / 12.0
    spin, spin_dot = frame.w + d.beta_dot, frame.w_dot + d.beta_ddot
    w = (d.alpha_dot * sb, -d.alpha_dot * cb, spin)
    w_dot = (d.alpha_ddot * sb + d.alpha_dot * spin * cb, -d.alpha_ddot * cb + d.alpha_dot * spin * sb, spin_dot)

    def inertia(v: Vec3) -> Vec3:
        along = u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
        return (rod * (v[0] - along * u[0]), rod * (v[1] - along * u[1]), rod * (v[2] - along * u[2]))

    iw_dot, iw = inertia(w_dot), inertia(w)
    gyro = (w[1] * iw[2] - w[2] * iw[1], w[2] * iw[0] - w[0] * iw[2], w[0] * iw[1] - w[1] * iw[0])
    return (-(iw_dot[0] + gyro[0]), -(iw_dot[1] + gyro[1]), -(iw_dot[2] + gyro[2]))
