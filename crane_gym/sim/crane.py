"""CraneSim: the full dynamic model (model doc, section 6) in a private PyBullet client.

Each instance owns one DIRECT physics client, steps at a fixed ``SimConfig.dt`` and
has no randomness of its own (callers pass explicit initial states). The driven motion
(base, slew, luff) follows commanded accelerations through :class:`Drive`; the cart
pitches, rolls and heaves on four push-only tyre springs; the cable masses swing freely.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import math
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pybullet as pb
from pybullet_utils.bullet_client import BulletClient

from crane_gym.dynamics.drive import ZERO_COMMAND, Command, Drive, boom_point_motion, point_acceleration
from crane_gym.errors import UserError
from crane_gym.params import CraneParams
from crane_gym.sim import rotations as rot
from crane_gym.sim.builder import CraneBody, build_crane, point_inertia
from crane_gym.sim.config import SimConfig
from crane_gym.stability.cable import double_pendulum_accelerations, payload_acceleration
from crane_gym.stability.geometry import (
    DOUBLE_BODIES,
    SINGLE_BODIES,
    Configuration,
    Vec3,
    body_masses,
    configuration,
    swing_angles,
)
from crane_gym.stability.margin import MarginResult
from crane_gym.stability.model import StabilityModel

#: Position gain of the driven joints' motors. They track the specified motion's velocity
#: (gain 1) and pull out the drift from where the joints should be at the start of the step
#: (a target at the step's end would add kp * v to the velocity and spike the acceleration).
DRIVE_POSITION_GAIN = 1.0
#: Force/torque limit of the driven joints' motors [N, N m]: far above what they carry.
DRIVE_FORCE = 1e5
#: Physics steps run by ``reset`` before time 0: new contacts carry no force on the
#: first step, which would otherwise read as lifted wheels.
WARMUP_STEPS = 5
#: |heave| [m] beyond which the simulation has blown up (a crane that tips over stays within it).
BLOW_UP_HEAVE = 10.0


def check_command(cmd: Command, cfg: SimConfig) -> None:
    """ValueError naming the first non-finite or out-of-range command."""
    limits = (cfg.accel_max, cfg.steer_rate_max, cfg.slew_accel_max, cfg.luff_accel_max)
    for name, value, limit in zip(Command._fields, cmd, limits, strict=True):
        if not math.isfinite(value):
            raise UserError(f"command {name}: must be finite, got {value}")
        if abs(value) > limit:
            raise UserError(f"command {name}: |{value}| exceeds the limit {limit}")


class SimulationError(RuntimeError):
    """The physics produced a non-finite or absurd state."""


@dataclass(slots=True)
class CraneState:
    """A snapshot in the model doc's terms. Angles in rad, SI units.

    The base frame is level, turned by ``psi``, origin on the ground under the cart
    centre; ``positions`` and ``accelerations`` are per body (cart, boom, [hook],
    payload) in it. Swing angles follow section 2, relative to the cart frame (the
    tilted cart body); ``phi2``/``theta2`` are the lower segment relative to the upper.
    ``accelerations`` are the model accelerations fed to the margin: the specified
    motion's rigid-body kinematics for cart and boom, the cable-tension solution for
    the cable masses (``stability/cable.py``), not noisy finite differences.
    """

    t: float
    x: float
    y: float
    psi: float
    v: float  #: front-axle speed (specified)
    gamma: float  #: steering angle (specified)
    psi_dot: float
    heave: float
    pitch: float
    roll: float
    heave_dot: float
    pitch_dot: float
    roll_dot: float
    alpha: float
    alpha_dot: float
    beta: float
    beta_dot: float
    phi: float
    theta: float
    phi_dot: float
    theta_dot: float
    phi2: float
    theta2: float
    phi2_dot: float
    theta2_dot: float
    payload_position: Vec3  #: world
    payload_velocity: Vec3  #: world
    tip: Vec3  #: boom tip, base frame
    positions: tuple[Vec3, ...]
    accelerations: tuple[Vec3, ...]
    wheel_forces: tuple[float, float, float, float]  #: normal force per wheel w1..w4 [N]
    wheels_in_contact: int
    #: the driven accelerations (v', gamma', beta'', alpha'') of the last physics step
    drive_accelerations: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    @property
    def wheel_lift(self) -> bool:
        """Exactly one wheel off the ground: on three wheels, still stable (doc s. 6)."""
        return self.wheels_in_contact == 3

    @property
    def bucking(self) -> bool:
        """Fewer than three wheels in contact: pivoting about a support edge (doc s. 6)."""
        return self.wheels_in_contact < 3


@dataclass(frozen=True, slots=True)
class StepReport:
    """The fewest wheels in ground contact over the substeps of one ``step`` call."""

    min_wheels_in_contact: int

    @property
    def bucked(self) -> bool:
        return self.min_wheels_in_contact < 3

    @property
    def wheel_lifted(self) -> bool:
        return self.min_wheels_in_contact == 3


@contextlib.contextmanager
def _silenced_c_stdout() -> Iterator[None]:
    """Send what C code writes to file descriptor 1 to /dev/null for a while."""
    sys.stdout.flush()
    saved, null = os.dup(1), os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    try:
        yield
    finally:
        ctypes.CDLL(None).fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def _cross(a: Vec3, b: Vec3) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class _Tilt:
    """The cart frame as the base frame tilted by Ry(pitch) Rx(roll) (the joint order)."""

    def __init__(self, pitch: float, roll: float, pitch_dot: float, roll_dot: float, psi_dot: float) -> None:
        self.cp, self.sp, self.cr, self.sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
        # angular velocity of the cart relative to the inertial frame, in base components
        self.w = (roll_dot * self.cp, pitch_dot, psi_dot - roll_dot * self.sp)

    def to_cart(self, v: Vec3) -> Vec3:
        """Base-frame components to cart-frame components: Rx(-roll) Ry(-pitch) v."""
        x = self.cp * v[0] - self.sp * v[2]
        z = self.sp * v[0] + self.cp * v[2]
        return (x, self.cr * v[1] + self.sr * z, -self.sr * v[1] + self.cr * z)

    def segment(self, top: Vec3, bottom: Vec3, v_top: Vec3, v_bottom: Vec3) -> tuple[Vec3, Vec3]:
        """Unit direction top -> bottom and its rate of change seen from the cart, in
        cart components (positions in the base frame, inertial velocities in base components)."""
        dx, dy, dz = bottom[0] - top[0], bottom[1] - top[1], bottom[2] - top[2]
        length = math.sqrt(dx * dx + dy * dy + dz * dz)
        d = (dx / length, dy / length, dz / length)
        tx, ty, tz = _cross(self.w, d)
        rate = (
            (v_bottom[0] - v_top[0]) / length - tx,
            (v_bottom[1] - v_top[1]) / length - ty,
            (v_bottom[2] - v_top[2]) / length - tz,
        )
        return self.to_cart(d), self.to_cart(rate)


class CraneSim:
    """PyBullet simulation of one crane.

    >>> sim = CraneSim(CraneParams(), payload_mass=1.0)
    >>> state = sim.reset(alpha=0.5, beta=0.0, settle=0.5)
    >>> state.wheels_in_contact, round(sum(state.wheel_forces) / (9.81 * 33.9), 3)
    (4, 1.0)
    >>> sim.close()
    """

    def __init__(
        self, params: CraneParams, config: SimConfig | None = None, payload_mass: float = 1.0, visual: bool = False
    ) -> None:
        self.params = params
        self.config = config or SimConfig()
        self._check_mass(payload_mass)
        self.payload_mass = payload_mass
        self.steer_max = self.params.gamma_max if self.config.steer_max is None else self.config.steer_max
        with _silenced_c_stdout():  # PyBullet prints "argv[0]=" on connect, which would corrupt --json output
            self.client = BulletClient(connection_mode=pb.DIRECT)
        self.ids: CraneBody = build_crane(self.client, params, self.config, payload_mass, visual)
        self._marker: int | None = None
        self._wheel_slot = {link: i for i, link in enumerate(self.ids.wheels)}
        self.model = StabilityModel(params)
        self.bodies = DOUBLE_BODIES if params.is_double else SINGLE_BODIES
        self._body_masses = body_masses(params, payload_mass)
        self._links = (self.ids.cart, self.ids.boom, *self.ids.masses)
        self._joints = (*self.ids.driven, *self.ids.passive)
        self._initial = self.client.saveState()
        cid = self.client._client  # bound calls skip BulletClient's per-call wrapper (~2 us each)
        self._get_joints = functools.partial(pb.getJointStates, self.ids.body, self._joints, physicsClientId=cid)
        self._get_links = functools.partial(
            pb.getLinkStates, self.ids.body, self._links, computeLinkVelocity=1, physicsClientId=cid
        )
        self._get_contacts = functools.partial(pb.getContactPoints, self.ids.body, self.ids.ground, physicsClientId=cid)
        self._step_physics = functools.partial(pb.stepSimulation, physicsClientId=cid)
        self._drive_motors = functools.partial(
            pb.setJointMotorControlArray,
            self.ids.body,
            self.ids.driven,
            pb.POSITION_CONTROL,
            forces=[DRIVE_FORCE] * 5,
            positionGains=[DRIVE_POSITION_GAIN] * 5,
            velocityGains=[1.0] * 5,
            physicsClientId=cid,
        )
        self.drive = Drive()
        self.t = 0.0

    def _check_mass(self, mass: float) -> None:
        if isinstance(mass, bool) or not isinstance(mass, (int, float)):
            raise UserError(f"payload_mass: must be a positive number of kg, got {mass!r}")
        self.params.check_payload_mass(mass)

    # ------------------------------------------------------------------ setup
    def set_payload_mass(self, mass: float) -> None:
        self._check_mass(mass)
        self.client.changeDynamics(
            self.ids.body, self.ids.masses[-1], mass=mass, localInertiaDiagonal=point_inertia(mass)
        )
        self.payload_mass = mass
        self._body_masses = body_masses(self.params, mass)

    def reset(
        self,
        alpha: float,
        beta: float,
        payload_mass: float | None = None,
        phi: float = 0.0,
        theta: float = 0.0,
        phi2: float = 0.0,
        theta2: float = 0.0,
        psi: float = 0.0,
        settle: float = 0.0,
    ) -> CraneState:
        """Put the crane at rest at luff ``alpha``, slew ``beta`` and heading ``psi``, the
        cable at the given swing (cart frame), the cart where its tyre springs carry it
        (``_spring_equilibrium``); then simulate ``settle`` seconds with zero commands."""
        cfg = self.config
        named = {"alpha": alpha, "beta": beta, "phi": phi, "theta": theta, "phi2": phi2, "theta2": theta2, "psi": psi}
        for name, value in named.items():
            if not math.isfinite(value):
                raise UserError(f"{name}: must be finite, got {value}")
        if not cfg.luff_min <= alpha <= cfg.luff_max:
            raise UserError(f"alpha: {alpha} rad outside the luff range [{cfg.luff_min}, {cfg.luff_max}]")
        self.client.restoreState(self._initial)
        if payload_mass is not None:
            self.set_payload_mass(payload_mass)
        ids, c = self.ids, self.client
        sink, tilt_y, tilt_x = self._spring_equilibrium(alpha, beta, phi, theta, phi2, theta2)
        x, y, yaw, slew, luff = ids.driven
        heave, pitch, roll = ids.passive
        for j, q in (
            (x, 0.0),
            (y, 0.0),
            (yaw, psi),
            (heave, sink),
            (pitch, tilt_y),
            (roll, tilt_x),
            (slew, beta),
            (luff, alpha),
        ):
            c.resetJointState(ids.body, j, q, 0.0)
        boom = rot.boom_orientation(alpha, beta)
        c.resetJointStateMultiDof(
            ids.body, ids.cables[0], rot.multiply(rot.conjugate(boom), rot.cable_orientation(phi, theta)), [0.0] * 3
        )
        if len(ids.cables) == 2:
            c.resetJointStateMultiDof(ids.body, ids.cables[1], rot.cable_orientation(phi2, theta2), [0.0] * 3)
        if cfg.fixed_cart:
            c.setJointMotorControlArray(
                ids.body, ids.passive, pb.POSITION_CONTROL, targetPositions=[sink, tilt_y, tilt_x], forces=[1e6] * 3
            )
        else:
            c.setJointMotorControlArray(
                ids.body, ids.passive, pb.VELOCITY_CONTROL, targetVelocities=[0.0] * 3, forces=[0.0] * 3
            )
        self.drive = Drive(psi=psi, beta=beta, alpha=alpha)
        for _ in range(WARMUP_STEPS):  # contacts form on the first steps after a reset
            self.step(ZERO_COMMAND, 1, check_contacts=False)
        self.t = 0.0
        if settle > 0.0:
            self.step(ZERO_COMMAND, round(settle / cfg.dt))
        return self.state()

    def _spring_equilibrium(
        self, alpha: float, beta: float, phi: float, theta: float, phi2: float, theta2: float
    ) -> tuple[float, float, float]:
        """Heave, pitch and roll at which four push-only tyre springs carry the crane at
        rest (small angles; a wheel at (x_i, y_i) sinks by heave - x_i pitch + y_i roll).
        Starting there avoids a settling transient that could lift a wheel by itself.
        Level with the mean sink when even three wheels cannot carry it (it tips)."""
        p = self.params
        config = configuration(p, alpha, beta, phi, theta, phi2, theta2)
        total = sum(self._body_masses)
        x_c = sum(m * r[0] for m, r in zip(self._body_masses, config.positions, strict=True)) / total
        y_c = sum(m * r[1] for m, r in zip(self._body_masses, config.positions, strict=True)) / total
        weight = total * p.g
        wheels = [(w[0], w[1]) for w in self.model.support]
        for lifted in (None, 0, 1, 2, 3):
            on = [i for i in range(4) if i != lifted]
            forces = self._support_forces([wheels[i] for i in on], weight, x_c, y_c)
            if forces is not None and min(forces) >= 0.0:
                # the plane through the compressions z_i = -F_i / k of the loaded wheels
                pts = [(wheels[i][0], wheels[i][1], -f / p.stiff) for i, f in zip(on, forces, strict=True)]
                a = np.array([[1.0, -x, y] for x, y, _ in pts])
                heave, pitch, roll = np.linalg.lstsq(a, np.array([z for *_, z in pts]), rcond=None)[0]
                if lifted is None or heave - wheels[lifted][0] * pitch + wheels[lifted][1] * roll >= 0.0:
                    return float(heave), float(pitch), float(roll)  # the lifted wheel clears the ground
        return -weight / (4.0 * p.stiff), 0.0, 0.0

    @staticmethod
    def _support_forces(wheels: list[tuple[float, float]], weight: float, x_c: float, y_c: float) -> list[float] | None:
        """Wheel loads balancing the weight at (x_c, y_c): four equal springs on a rigid
        plate (doc s. 6: F_i = W/4 (1 + 4 x_c x_i / l_c^2 + 4 y_c y_i / b_c^2) for the
        rectangle) or, on three wheels, the statically determinate split."""
        n = len(wheels)
        a = np.array([[1.0] * n, [w[0] for w in wheels], [w[1] for w in wheels]])
        b = np.array([weight, weight * x_c, weight * y_c])
        if n == 3:
            try:
                return list(np.linalg.solve(a, b))
            except np.linalg.LinAlgError:
                return None
        # minimum-norm solution = equal springs on a rigid plate (compressions linear in x, y)
        return list(np.linalg.lstsq(a, b, rcond=None)[0])

    # ------------------------------------------------------------------ stepping
    def step(self, command: Command, substeps: int = 1, check_contacts: bool = True) -> StepReport:
        """Advance ``substeps`` physics steps under ``command`` (held constant).

        With ``check_contacts`` the wheel contacts are counted after every substep, so
        a bucking that lasts a single substep is reported; without, only after the last."""
        check_command(command, self.config)
        if not isinstance(substeps, int) or substeps < 1:
            raise UserError(f"substeps: expected a positive integer, got {substeps!r}")
        d, cfg, l_c = self.drive, self.config, self.params.l_c
        drive_motors, step_physics = self._drive_motors, self._step_physics
        least = 4
        for _ in range(substeps):
            now = [d.x, d.y, d.psi, d.beta, d.alpha]  # where the joints should be at the step's start
            vx, vy, psi_dot = d.advance(command, cfg, self.steer_max, l_c)
            drive_motors(targetPositions=now, targetVelocities=[vx, vy, psi_dot, d.beta_dot, d.alpha_dot])

            step_physics()
            if check_contacts:
                least = min(least, self._wheels_in_contact())
        self.t += substeps * cfg.dt
        return StepReport(least if check_contacts else self._wheels_in_contact())

    def _wheel_forces(self) -> list[float]:
        forces = [0.0, 0.0, 0.0, 0.0]
        slot = self._wheel_slot
        for cp in self._get_contacts():
            forces[slot[cp[3]]] += cp[9]
        return forces

    def _wheels_in_contact(self) -> int:
        return sum(1 for f in self._wheel_forces() if f > 0.0)

    # ------------------------------------------------------------------ readout
    def state(self) -> CraneState:
        """Read the simulation into a :class:`CraneState` (raises SimulationError on a blow-up)."""
        p, d = self.params, self.drive
        js = self._get_joints()
        qx, qy, psi, beta, alpha, heave, pitch, roll = (s[0] for s in js)
        psi_dot, beta_dot, alpha_dot, heave_dot, pitch_dot, roll_dot = (s[1] for s in js[2:])
        if not (
            math.isfinite(heave + pitch + roll + psi + heave_dot + pitch_dot + roll_dot) and abs(heave) < BLOW_UP_HEAVE
        ):
            raise SimulationError(f"physics blew up at t = {self.t:.3f} s: heave {heave}, pitch {pitch}, roll {roll}")
        links = self._get_links()
        cps, sps = math.cos(psi), math.sin(psi)
        positions, velocities = [], []
        tip_frame = (links[2][4], None, None, None, None, None, links[1][7])  # boom tip; boom spin as its "velocity"
        for ls in (*links, tip_frame):
            x, y = ls[0][0] - qx, ls[0][1] - qy
            positions.append((cps * x + sps * y, -sps * x + cps * y, ls[0][2]))
            vx, vy, vz = ls[6]
            velocities.append((cps * vx + sps * vy, -sps * vx + cps * vy, vz))
        tip, w_boom = positions.pop(), velocities.pop()
        boom, v_boom = positions[1], velocities[1]
        spin = _cross(w_boom, (tip[0] - boom[0], tip[1] - boom[1], tip[2] - boom[2]))
        v_tip = (v_boom[0] + spin[0], v_boom[1] + spin[1], v_boom[2] + spin[2])

        # model accelerations (see CraneState)
        l_c, g = p.l_c, (0.0, 0.0, -p.g)
        acc_cart = point_acceleration(d, l_c, positions[0])
        (vel_com, acc_com), (vel_tip, acc_tip_rel) = boom_point_motion(d, p, (p.l_bcom, p.l_b))
        acc_boom = point_acceleration(d, l_c, boom, vel_com, acc_com)
        acc_tip = point_acceleration(d, l_c, tip, vel_tip, acc_tip_rel)
        if p.is_double:
            acc_hook, acc_payload = double_pendulum_accelerations(
                g,
                acc_tip,
                tip,
                positions[2],
                positions[3],
                v_tip,
                velocities[2],
                velocities[3],
                p.m1,
                self.payload_mass,
            )
            accelerations = (acc_cart, acc_boom, acc_hook, acc_payload)
        else:
            accelerations = (
                acc_cart,
                acc_boom,
                payload_acceleration(g, acc_tip, tip, positions[2], v_tip, velocities[2]),
            )

        # swing angles and rates relative to the cart frame (the base frame tilted by pitch, roll)
        tilt = _Tilt(pitch, roll, pitch_dot, roll_dot, psi_dot)
        phi, theta, phi_dot, theta_dot = swing_angles(*tilt.segment(tip, positions[2], v_tip, velocities[2]))
        phi2 = theta2 = phi2_dot = theta2_dot = 0.0
        if p.is_double:
            d2, d2_dot = tilt.segment(positions[2], positions[3], velocities[2], velocities[3])
            w1 = (theta_dot * math.cos(phi), -phi_dot, theta_dot * math.sin(phi))  # of Ry(-phi) Rx(theta)
            turn = _cross(w1, d2)
            r1_inv = rot.conjugate(rot.cable_orientation(phi, theta))
            e = rot.rotate(r1_inv, d2)
            e_dot = rot.rotate(r1_inv, (d2_dot[0] - turn[0], d2_dot[1] - turn[1], d2_dot[2] - turn[2]))
            phi2, theta2, phi2_dot, theta2_dot = swing_angles(e, e_dot)

        forces = self._wheel_forces()
        return CraneState(
            t=self.t,
            x=qx,
            y=qy,
            psi=psi,
            v=d.v,
            gamma=d.gamma,
            psi_dot=psi_dot,
            heave=heave,
            pitch=pitch,
            roll=roll,
            heave_dot=heave_dot,
            pitch_dot=pitch_dot,
            roll_dot=roll_dot,
            alpha=alpha,
            alpha_dot=alpha_dot,
            beta=beta,
            beta_dot=beta_dot,
            phi=phi,
            theta=theta,
            phi_dot=phi_dot,
            theta_dot=theta_dot,
            phi2=phi2,
            theta2=theta2,
            phi2_dot=phi2_dot,
            theta2_dot=theta2_dot,
            payload_position=links[-1][0],
            payload_velocity=links[-1][6],
            tip=tip,
            positions=tuple(positions),
            accelerations=accelerations,
            wheel_forces=tuple(forces),
            wheels_in_contact=sum(1 for f in forces if f > 0.0),
            drive_accelerations=(d.v_dot, d.gamma_dot, d.beta_ddot, d.alpha_ddot),
        )

    def margin(self, state: CraneState) -> MarginResult:
        """Force-angle margin of a simulated state, with its model accelerations
        (D'Alembert). At rest it equals the static analytic margin."""
        config = Configuration(self.bodies, state.positions, state.tip)
        return self.model.evaluate(config, self.payload_mass, state.accelerations, xp=math)

    # ------------------------------------------------------------------ rendering
    def set_marker(self, xy: tuple[float, float], radius: float) -> None:
        """Show a flat green disc on the ground at world ``xy`` (the delivery target)."""
        c = self.client
        if self._marker is None:
            look = c.createVisualShape(pb.GEOM_CYLINDER, radius=radius, length=0.01, rgbaColor=(0.1, 0.7, 0.2, 0.8))
            self._marker = c.createMultiBody(baseMass=0.0, baseVisualShapeIndex=look)
        c.resetBasePositionAndOrientation(self._marker, (xy[0], xy[1], 0.005), (0.0, 0.0, 0.0, 1.0))

    def render_rgb(self, width: int, height: int, distance: float = 4.5) -> np.ndarray:
        """An RGB image (height, width, 3) from a camera that follows the cart from behind
        and above (TinyRenderer: headless). Needs ``visual=True``. The ground is not drawn,
        so a payload hanging below the ground plane (it collides with nothing) stays in view."""
        c = self.client
        (qx, _), (qy, _), (psi, _) = (s[:2] for s in self._get_joints()[:3])
        view = c.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=(qx, qy, 0.8),
            distance=distance,
            yaw=math.degrees(psi) - 60.0,
            pitch=-25.0,
            roll=0.0,
            upAxisIndex=2,
        )
        projection = c.computeProjectionMatrixFOV(fov=60.0, aspect=width / height, nearVal=0.1, farVal=60.0)
        _, _, rgba, _, _ = c.getCameraImage(width, height, view, projection, renderer=pb.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    def close(self) -> None:
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    def __enter__(self) -> CraneSim:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
