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


def _add_visuals(
    client: BulletClient, p: CraneParams, add, cart: int, wheels: tuple[int, ...], boom: int, masses: tuple[int, ...]
) -> None:
    """Shapes for the camera, each on a massless fixed link placed where it belongs."""

    def shape(kind: int, colour: str, **kw) -> int:
        return client.createVisualShape(kind, rgbaColor=COLOURS[colour], **kw)

    fixed = pb.JOINT_FIXED
    add(
        0.0,
        cart,
        fixed,
        (0, 0, 1),
        pos=(0.0, 0.0, 2 * p.r),
        look=shape(pb.GEOM_BOX, "cart", halfExtents=[p.l_c / 2, p.b_c / 2, 0.04]),
    )
    for w in wheels:
        add(0.0, w, fixed, (0, 0, 1), look=shape(pb.GEOM_SPHERE, "wheel", radius=p.r))
    add(
        0.0,
        boom,
        fixed,
        (0, 0, 1),
        pos=(p.l_b / 2, 0.0, 0.0),
        look=shape(pb.GEOM_BOX, "boom", halfExtents=[p.l_b / 2, 0.03, 0.03]),
    )
    segments = (p.l1, p.l2) if p.is_double else (p.l,)
    for link, length, colour in zip(
        masses, segments, ("hook", "payload") if p.is_double else ("payload",), strict=True
    ):
        add(
            0.0,
            link,
            fixed,
            (0, 0, 1),
            pos=(0.0, 0.0, -length / 2),
            look=shape(pb.GEOM_CYLINDER, "cable", radius=0.006, length=length),
        )
        add(
            0.0,
            link,
            fixed,
            (0, 0, 1),
            pos=(0.0, 0.0, -length),
            look=shape(pb.GEOM_SPHERE, colour, radius=0.06 if colour == "payload" else 0.04),
        )


def point_inertia(mass: float) -> tuple[float, float, float]:
    return (mass * POINT_GYRATION_M**2,) * 3


#: Colours (RGBA) of the rendered parts.
COLOURS = {"cart": (0.35, 0.4, 0.5, 1), "wheel": (0.1, 0.1, 0.1, 1), "boom": (0.95, 0.7, 0.1, 1),
           "cable": (0.05, 0.05, 0.05, 1), "hook": (0.3, 0.3, 0.3, 1), "payload": (0.85, 0.15, 0.1, 1)}  # fmt: skip


def build_crane(
    client: BulletClient, p: CraneParams, cfg: SimConfig, payload_mass: float, visual: bool = False
) -> CraneBody:
    """Create the ground plane and the crane in ``client``; ``visual`` adds shapes for
    rendering (massless fixed links, which the physics does not feel)."""
    client.setGravity(0.0, 0.0, -p.g)
    client.setTimeStep(cfg.dt)
    client.setPhysicsEngineParameter(numSolverIterations=cfg.solver_iterations, deterministicOverlappingPairs=1)
    ground = client.createMultiBody(0.0, client.createCollisionShape(pb.GEOM_PLANE))  # no visual: see render_rgb
    wheel_shape = client.createCollisionShape(pb.GEOM_SPHERE, radius=p.r)

    links: list[dict] = []

    def add(
        mass, parent, joint, axis, pos=(0.0, 0.0, 0.0), com=(0.0, 0.0, 0.0), shape=-1, inertia=None, look=-1
    ) -> int:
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
                "visual": look,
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
    if visual:
        _add_visuals(client, p, add, cart, wheels, boom, masses)

    n = len(links)
    body = client.createMultiBody(
        baseMass=0.0,
        linkMasses=[lk["mass"] for lk in links],
        linkCollisionShapeIndices=[lk["shape"] for lk in links],
        linkVisualShapeIndices=[lk["visual"] for lk in links],
        linkPositions=[lk["pos"] for lk in links],
        linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkInertialFramePositions=[lk["com"] for lk in links],
        linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * n,
        linkParentIndices=[lk["parent"] + 1 for lk in links],
        linkJointTypes=[lk["joint"] for lk in links],
        linkJointAxis=[lk["axis"] for lk in links],
    )
    # Bullet stores the links depth first, so a link added later under an earlier parent
    # moves; PyBullet names link k of the list "link{k+1}", which maps the two orders.
    at = {int(client.getJointInfo(body, j)[12].decode()[4:]) - 1: j for j in range(n)}
    client.changeDynamics(ground, -1, lateralFriction=0.0, rollingFriction=0.0, spinningFriction=0.0)
    for k, lk in enumerate(links):
        j = at[k]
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
            at[w],
            contactStiffness=p.stiff,
            contactDamping=p.damp,
            lateralFriction=0.0,
            rollingFriction=0.0,
            spinningFriction=0.0,
        )
    cables = tuple(at[k] for k, lk in enumerate(links) if lk["joint"] == SPHERICAL)
    return CraneBody(
        body,
        ground,
        tuple(at[k] for k in (x, y, yaw, slew, boom)),
        tuple(at[k] for k in (heave, pitch, cart)),
        at[cart],
        tuple(at[w] for w in wheels),
        at[boom],
        cables,
        tuple(at[m] for m in masses),
    )
