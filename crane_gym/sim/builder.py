"""Builds the crane multibody procedurally from CraneParams (no URDF repeats the numbers).

Chain of links (joint i moves link i; model doc, section 6):

    x, y (prismatic, driven) -> yaw (revolute z, driven)      the base frame, moved in the plane
    -> heave (prismatic z) -> pitch (revolute y) -> cart (revolute x: roll)   passive
       -> wheels w1..w4 (fixed; sphere contacts, spring-damper, frictionless)
       -> slew (revolute z, driven) -> boom (revolute about -y: luff alpha, driven)
          -> cable (spherical) -> payload             single pendulum
          -> cable (spherical) -> hook -> cable (spherical) -> payload   double

The heave, pitch and roll joints sit on the ground under the cart centre (the origin of
the cart frame), so the driven base pushes the cart there, as tyre friction would: an
inertial force at the centre of mass then tips the cart with its full height as lever
arm, the couple M a h_com of the model doc (section 4), not the height above a joint.

Massless parts of the model get 1e-4 kg so the articulated-body solver stays regular;
the payload and hook are point masses with a 1 cm radius of gyration. Link and joint
damping are zero, default motors are disabled (pybullet-notes pitfalls 1-2).
"""

from __future__ import annotations

from dataclasses import dataclass

import pybullet as pb
from pybullet_utils.bullet_client import BulletClient

from crane_gym.params import CraneParams
from crane_gym.sim.config import SimConfig

MASSLESS_KG = 1e-4
POINT_GYRATION_M = 0.01


@dataclass(frozen=True)
class CraneBody:
    """PyBullet ids of the crane and the ground, and the link index of each part."""

    body: int
    ground: int
    driven: tuple[int, ...]  #: x, y, yaw, slew, luff
    passive: tuple[int, ...]  #: heave, pitch, roll
    cart: int
    wheels: tuple[int, ...]  #: w1..w4 (rear-left, front-left, front-right, rear-right)
    boom: int
    cables: tuple[int, ...]  #: spherical joints, top down
    masses: tuple[int, ...]  #: hook (double only) and payload links


def point_inertia(mass: float) -> tuple[float, float, float]:
    return (mass * POINT_GYRATION_M**2,) * 3


def build_crane(client: BulletClient, p: CraneParams, cfg: SimConfig, payload_mass: float) -> CraneBody:
    """Create the ground plane and the crane in ``client``."""
    client.setGravity(0.0, 0.0, -p.g)
    client.setTimeStep(cfg.dt)
    client.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations, deterministicOverlappingPairs=1)
    ground = client.createMultiBody(0.0, client.createCollisionShape(pb.GEOM_PLANE))
    wheel_shape = client.createCollisionShape(pb.GEOM_SPHERE, radius=p.r)

    links: list[dict] = []

    def add(mass, parent, joint, axis, pos=(0.0, 0.0, 0.0), com=(0.0, 0.0, 0.0), shape=-1, inertia=None) -> int:
        links.append(
            {
                "mass": mass,
                "parent": parent,
                "joint": joint,
                "axis": axis,
                "pos": pos,
                "com": com,
                "shape": shape,
                "inertia": inertia,
            }
        )
        return len(links) - 1

    PRISMATIC, REVOLUTE, FIXED, SPHERICAL = pb.JOINT_PRISMATIC, pb.JOINT_REVOLUTE, pb.JOINT_FIXED, pb.JOINT_SPHERICAL
    x = add(MASSLESS_KG, -1, PRISMATIC, (1, 0, 0))
    y = add(MASSLESS_KG, x, PRISMATIC, (0, 1, 0))
    yaw = add(MASSLESS_KG, y, REVOLUTE, (0, 0, 1))
    heave = add(MASSLESS_KG, yaw, PRISMATIC, (0, 0, 1))
    pitch = add(MASSLESS_KG, heave, REVOLUTE, (0, 1, 0))
    plate = (p.m_c * p.b_c**2 / 12, p.m_c * p.l_c**2 / 12, p.m_c * (p.l_c**2 + p.b_c**2) / 12)
    cart = add(p.m_c, pitch, REVOLUTE, (1, 0, 0), com=(p.l_com, p.b_com, 2 * p.r), inertia=plate)
    corners = ((-1, 1), (1, 1), (1, -1), (-1, -1))
    wheels = tuple(
        add(0.0, cart, FIXED, (0, 0, 1), pos=(sx * p.l_c / 2, sy * p.b_c / 2, p.r), shape=wheel_shape)
        for sx, sy in corners
    )
    slew = add(MASSLESS_KG, cart, REVOLUTE, (0, 0, 1), pos=(p.l_a, 0.0, 2 * p.r))
    rod = p.m_b * p.l_b**2 / 12
    boom = add(
        p.m_b,
        slew,
        REVOLUTE,
        (0, -1, 0),
        pos=(p.l_a2, 0.0, p.h),
        com=(p.l_bcom, 0.0, 0.0),
        inertia=(1e-3 * rod, rod, rod),
    )
    if p.is_double:
        hook = add(
            p.m1, boom, SPHERICAL, (0, 0, 1), pos=(p.l_b, 0.0, 0.0), com=(0.0, 0.0, -p.l1), inertia=point_inertia(p.m1)
        )
        payload = add(payload_mass, hook, SPHERICAL, (0, 0, 1), pos=(0.0, 0.0, -p.l1), com=(0.0, 0.0, -p.l2))
        masses = (hook, payload)
    else:
        payload = add(payload_mass, boom, SPHERICAL, (0, 0, 1), pos=(p.l_b, 0.0, 0.0), com=(0.0, 0.0, -p.l))
        masses = (payload,)
    links[payload]["inertia"] = point_inertia(payload_mass)

    n = len(links)
    body = client.createMultiBody(
        baseMass=0.0,
        linkMasses=[lk["mass"] for lk in links],
        linkCollisionShapeIndices=[lk["shape"] for lk in links],
        linkVisualShapeIndices=[-1] * n,
        linkPositions=[lk["pos"] for lk in links],
        linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkInertialFramePositions=[lk["com"] for lk in links],
        linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkParentIndices=[lk["parent"] + 1 for lk in links],
        linkJointTypes=[lk["joint"] for lk in links],
        linkJointAxis=[lk["axis"] for lk in links],
    )
    client.changeDynamics(ground, -1, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0)
    for j, lk in enumerate(links):
        inertia = lk["inertia"] or (MASSLESS_KG * POINT_GYRATION_M**2,) * 3
        client.changeDynamics(
            body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0, localInertiaDiagonal=inertia
        )
        if lk["joint"] in (PRISMATIC, REVOLUTE):
            client.setJointMotorControl2(body, j, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=0.0)
        elif lk["joint"] == SPHERICAL:
            client.setJointMotorControlMultiDof(
                body,
                j,
                pb.POSITION_CONTROL,
                targetPosition=[0, 0, 0, 1],
                positionGain=0,
                velocityGain=1,
                force=[0, 0, 0],
            )
    for w in wheels:
        client.changeDynamics(
            body,
            w,
            contactStiffness=p.stiff,
            contactDamping=p.damp,
            lateralFriction=0.0,
            rollingFriction=0.0,
            spinningFriction=0.0,
        )
    cables = tuple(j for j, lk in enumerate(links) if lk["joint"] == SPHERICAL)
    return CraneBody(body, ground, (x, y, yaw, slew, boom), (heave, pitch, cart), cart, wheels, boom, cables, masses)
