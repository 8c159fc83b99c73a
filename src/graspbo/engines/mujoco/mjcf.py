"""The MuJoCo model as MJCF text, written from the project's specs (never a hand-made copy).

- The hand, from :class:`~graspbo.sim.hand.spec.HandSpec`: the palm box (a free body welded to
  a mocap body, as PyBullet's free hand is held by a constraint), three fingers of two box
  phalanges with their flexion joints and ranges, link inertias as the hand's URDF writes them
  (the joint armature included), the fingertip pads' 4x4 taxel sites of
  :class:`~graspbo.sim.tactile.TactileSpec`, and one actuator per joint carrying the closing
  law: the tendon coupling of the fingers is their shared closure command ``s`` in [0, 1],
  each joint's reference being ``preshape + s (target - preshape)`` (the spec's ratios), with
  the joint's stiffness and damping as the actuator's gains and the torque limit as its force
  range (:func:`closure_gains`).
- A described robot's hand, from its URDF part (:mod:`graspbo.engines.mujoco.described`), with
  the same actuators; its contacts with the object are stiffer (:func:`scene_mjcf`).
- The object, from its convex parts (:mod:`graspbo.sim.objects.parts`): one geom per part;
  the URDF's mass at the URDF's centre of mass (as PyBullet takes them), the inertia tensor
  that of the parts' volume of that mass (:func:`object_inertia`).
- The table, from :class:`~graspbo.sim.world.TableSpec`.

Friction follows Bullet's rule (the product of the two bodies' coefficients), which MuJoCo's
own rule (the larger one) would not give: the object's geoms win against the hand's (a higher
``priority``) with the product of the two coefficients, and the object-table contacts are
explicit pairs with theirs.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from graspbo.engines.mujoco.described import described_hand_mjcf
from graspbo.engines.mujoco.model_names import (
    HAND_COLLISION,
    HAND_GROUP,
    OBJECT,
    OBJECT_GROUP,
    PALM,
    PALM_TARGET,
    STIFF_TIME_CONSTANT,
    TABLE_GROUP,
    TAXEL_GROUP,
    TAXEL_HALF_THICKNESS,
)
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand.spec import PHALANGES, HandSpec
from graspbo.sim.objects.parts import ConvexPart, ObjectParts
from graspbo.sim.tactile import TactileSpec
from graspbo.sim.world import TableSpec
from graspbo.transforms import matrix_to_quaternion

#: Time constant of a described hand's contacts with the object, seconds (see
#: :func:`scene_mjcf`).
DESCRIBED_CONTACT_TIME_CONSTANT = STIFF_TIME_CONSTANT
#: Time constant a described hand's contacts with the object start each closing from, seconds:
#: MuJoCo's default. A free hand's pose may start with the palm or a finger in the object (such
#: links are only counted, ``n_j``, as the paper counts them), and at the stiff constant MuJoCo
#: pushes them apart within milliseconds: a Panda palm at a 100 g box's face flung it 29 cm where
#: PyBullet moved it 8 mm. The contacts stiffen from this constant to
#: :data:`DESCRIBED_CONTACT_TIME_CONSTANT` over :data:`OVERLAP_EASE_TIME`
#: (:meth:`graspbo.engines.mujoco.scene.MujocoScene.ease_hand_contacts`).
OVERLAP_TIME_CONSTANT = 0.02
#: Seconds after the closing starts over which a described hand's contacts stiffen: five of
#: the starting time constants, over which MuJoCo resolves an overlap.
OVERLAP_EASE_TIME = 0.1


@dataclass(frozen=True)
class MujocoPhysics:
    """MuJoCo settings of the world.

    Parameters
    ----------
    time_step : float
        Simulation step, seconds, default 0.002 (MuJoCo's own default; the fingers' PD law is
        implicit in its ``implicitfast`` integrator, so no smaller step is needed).
    gravity : float
        Gravitational acceleration along world -z, m/s², default 9.81.
    impratio : float
        Ratio of frictional to normal constraint impedance, default 10 (MuJoCo's advice for
        grasping: it makes the soft friction ten times stiffer than MuJoCo's default).
    noslip_iterations : int
        Iterations of MuJoCo's noslip solver after the main one, default 2. The main solver's
        friction is soft: under a steady tangential load inside the friction cone a contact
        still slides at a speed proportional to the load (measured, MuJoCo 4.2.0: a
        translation-only sphere pressed on a pad with 2 N and pushed with 0.4 N creeps
        0.55 mm/s at impratio 10, 5.5 mm/s at impratio 1); the noslip pass solves the friction
        again without that softness, and from 2 iterations the contact sticks.
    object_settle_time : float
        Longest time the object is left to come to rest before the state is saved, seconds,
        default 2.0.
    """

    time_step: float = 0.002
    gravity: float = 9.81
    impratio: float = 10.0
    noslip_iterations: int = 2
    object_settle_time: float = 2.0

    def __post_init__(self) -> None:
        if not (0.0 < self.time_step <= 0.01):
            raise ValueError(f"time_step must be in (0, 0.01] s, got {self.time_step}")
        if not (self.impratio >= 1.0 and self.object_settle_time > 0.0
                and self.noslip_iterations >= 0):
            raise ValueError("MujocoPhysics needs impratio >= 1, noslip_iterations >= 0 and "
                             "object_settle_time > 0")

    def steps(self, seconds: float) -> int:
        """Number of steps covering ``seconds`` (at least one)."""
        return max(1, int(np.ceil(seconds / self.time_step - 1e-9)))


def _numbers(values: object) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(values, dtype=float).ravel())


def _quat(rotation: np.ndarray) -> str:
    """MuJoCo's (w, x, y, z) text of a rotation matrix."""
    x, y, z, w = matrix_to_quaternion(rotation)
    return _numbers([w, x, y, z])


def _box_inertia(mass: float, size: tuple[float, float, float], armature: float) -> np.ndarray:
    """Principal inertias of a solid box (full edge lengths ``size``) plus ``armature``."""
    x, y, z = size
    return mass * np.array([y * y + z * z, x * x + z * z, x * x + y * y]) / 12.0 + armature


def closure_gains(law: ClosingLaw) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MuJoCo ``general`` actuator parameters of the closing law, one row per joint.

    The force of joint ``j`` at closure command ``s`` is ``gain s + bias0 + bias1 q + bias2
    qdot = k (q_ref(s) - q) - d qdot``, clipped to the torque limit, with ``q_ref(s) =
    preshape + s (target - preshape)``.

    Returns
    -------
    gain : ndarray, shape (n, 1)
    bias : ndarray, shape (n, 3)
    limit : ndarray, shape (n,)
    """
    start = law.spec.preshape_angles
    travel = law.spec.target_angles - start
    gain = (law.k * travel)[:, None]
    bias = np.column_stack([law.k * start, -law.k, -law.d])
    return gain, bias, law.torque_limit


def _taxel_sites(name: str, tactile: TactileSpec, hand: HandSpec) -> list[str]:
    centers = tactile.taxel_centers(hand)
    half = 0.45 * tactile.pitch
    return [f'<site name="{name}_taxel_{r}_{c}" type="box" group="{TAXEL_GROUP}" '
            f'pos="{_numbers(centers[r, c])}" size="{TAXEL_HALF_THICKNESS} {half} {half}" '
            'rgba="0.9 0.9 0.2 1"/>'
            for r in range(tactile.rows) for c in range(tactile.cols)]


def _phalanx(name: str, length: float, mass: float, spec: HandSpec, rgba: str) -> str:
    t, w = spec.finger_thickness, spec.finger_width
    inertia = _box_inertia(mass, (t, w, length), spec.joint_armature)
    return (f'<inertial pos="0 0 {length / 2:.9g}" mass="{mass:.9g}" '
            f'diaginertia="{_numbers(inertia)}"/>'
            f'<geom name="{name}" type="box" group="{HAND_GROUP}" {HAND_COLLISION} '
            f'size="{t / 2:.9g} {w / 2:.9g} {length / 2:.9g}" pos="0 0 {length / 2:.9g}" '
            f'rgba="{rgba}" '
            f'friction="{spec.lateral_friction:.9g} 0 0"/>')


def _finger(spec: HandSpec, index: int, tactile: TactileSpec) -> str:
    finger = spec.fingers[index]
    proximal, distal = (f"{finger.name}_{phalanx}" for phalanx in PHALANGES)
    yaw = finger.outward
    quat = _numbers([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    joint = ('<joint name="{}" type="hinge" axis="0 -1 0" range="{:.9g} {:.9g}" '
             f'solreflimit="{STIFF_TIME_CONSTANT:.9g} 1"/>')
    sites = "".join(_taxel_sites(distal, tactile, spec))
    return (f'<body name="{proximal}" pos="{finger.base[0]:.9g} {finger.base[1]:.9g} 0" '
            f'quat="{quat}">'
            + joint.format(proximal, *spec.proximal_limits)
            + _phalanx(proximal, spec.proximal_length, spec.proximal_mass, spec,
                       "0.55 0.55 0.6 1")
            + f'<body name="{distal}" pos="0 0 {spec.proximal_length:.9g}">'
            + joint.format(distal, *spec.distal_limits)
            + _phalanx(distal, spec.distal_length, spec.distal_mass, spec, "0.2 0.5 0.8 1")
            + sites + "</body></body>")


def hand_mjcf(spec: HandSpec, tactile: TactileSpec, position: np.ndarray) -> str:
    """The hand's bodies (palm frame at ``position``, world axes), for ``<worldbody>``.

    The palm's inertial frame is the palm frame, as in the hand's URDF; gravity on the palm is
    compensated, as the constraint of PyBullet's free hand carries it, while the fingers
    weigh on their joints.
    """
    px, py, pt = spec.palm_size
    inertia = _box_inertia(spec.palm_mass, (px, py, pt), 0.0)
    fingers = "".join(_finger(spec, i, tactile) for i in range(spec.n_fingers))
    where = _numbers(position)
    return (f'<body name="{PALM_TARGET}" mocap="true" pos="{where}"/>'
            f'<body name="{PALM}" pos="{where}" gravcomp="1">'
            f'<freejoint name="{PALM}"/>'
            f'<inertial pos="0 0 0" mass="{spec.palm_mass:.9g}" '
            f'diaginertia="{_numbers(inertia)}"/>'
            f'<geom name="{PALM}" type="box" group="{HAND_GROUP}" {HAND_COLLISION} '
            f'size="{px / 2:.9g} {py / 2:.9g} {pt / 2:.9g}" pos="0 0 {-pt / 2:.9g}" '
            f'rgba="0.35 0.35 0.4 1" friction="{spec.lateral_friction:.9g} 0 0"/>'
            + fingers + "</body>")


def couplings_mjcf(hand: HandModel) -> str:
    """The joint equalities of the hand's coupled joints (``q_j = ratio q_i + offset``: MuJoCo's
    ``polycoef`` of joint2's position): the palm weld's time constant and an impedance of
    0.99-0.999, so a Panda finger following the other under the 70 N drive against a can lags
    it by 0.12-0.16 mm (at MuJoCo's default impedance, 0.7-0.9 mm; PyBullet's gear, 0.01-0.08
    mm)."""
    names = hand.joint_names
    return "".join(f'<joint joint1="{names[joint]}" joint2="{names[followed]}" '
                   f'polycoef="{offset:.9g} {ratio:.9g} 0 0 0" '
                   f'solref="{STIFF_TIME_CONSTANT:.9g} 1" solimp="0.99 0.999 0.001"/>'
                   for joint, followed, ratio, offset in hand.couplings)


def actuators_mjcf(spec: HandModel) -> str:
    """The ``<actuator>`` element: the closing law of the spec's stiffness on every joint."""
    gain, bias, limit = closure_gains(ClosingLaw(spec))
    rows = [f'<general name="{name}" joint="{name}" ctrlrange="0 1" gainprm="{gain[j, 0]:.9g}" '
            f'biastype="affine" biasprm="{_numbers(bias[j])}" '
            f'forcerange="{-limit[j]:.9g} {limit[j]:.9g}"/>'
            for j, name in enumerate(spec.joint_names)]
    return "<actuator>" + "".join(rows) + "</actuator>"


def _part_geom(index: int, part: ConvexPart, friction: float) -> str:
    where = f'pos="{_numbers(part.position)}" quat="{_quat(part.rotation)}"'
    common = (f'name="{OBJECT}_{index}" group="{OBJECT_GROUP}" friction="{friction:.9g} 0 0" '
              f'priority="1" rgba="0.8 0.6 0.3 1" {where}')
    if part.kind == "mesh":
        return f'<geom type="mesh" mesh="{OBJECT}_{index}" {common}/>'
    return f'<geom type="{part.kind}" size="{_numbers(part.size)}" {common}/>'


def object_mjcf(parts: ObjectParts, inertial: str, friction: float, position: np.ndarray,
                rotation: np.ndarray, solref: float | None = None) -> tuple[str, str]:
    """The object's mesh assets and body (link frame at ``position``, ``rotation``), with its
    ``inertial`` element (empty: from the geoms at unit density) and the hand-object
    ``friction`` on every part (and the hand-object contacts' time constant ``solref``,
    seconds, when given: the object's geoms win the contact's parameters)."""
    assets = "".join(f'<mesh name="{OBJECT}_{i}" vertex="{_numbers(part.vertices)}"/>'
                     for i, part in enumerate(parts.parts) if part.kind == "mesh")
    geoms = "".join(_part_geom(i, part, friction) for i, part in enumerate(parts.parts))
    if solref is not None:
        geoms = geoms.replace(' priority="1" ', f' priority="1" solref="{solref:.9g} 1" ')
    body = (f'<body name="{OBJECT}" pos="{_numbers(position)}" quat="{_quat(rotation)}">'
            f'<freejoint name="{OBJECT}"/>{inertial}{geoms}</body>')
    return assets, body


def object_inertia(parts: ObjectParts) -> str:
    """The object's ``<inertial>``: the URDF's mass at its centre of mass, with the inertia
    tensor of the parts' volume (meshes as their convex hulls, as MuJoCo computes it) filled
    uniformly with that mass, moved to that centre by the parallel axis theorem."""
    assets, body = object_mjcf(parts, "", 1.0, np.zeros(3), np.eye(3))
    model = mujoco.MjModel.from_xml_string(
        f'<mujoco><default><geom density="1"/></default><asset>{assets}</asset>'
        f"<worldbody>{body}</worldbody></mujoco>")
    index = model.body(OBJECT).id
    volume = float(model.body_mass[index])
    axes = np.zeros(9)
    mujoco.mju_quat2Mat(axes, model.body_iquat[index])
    rotation = axes.reshape(3, 3)
    density = parts.mass / volume
    about_centroid = density * rotation @ np.diag(model.body_inertia[index]) @ rotation.T
    offset = parts.center - model.body_ipos[index]
    tensor = about_centroid + parts.mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))
    full = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
    return (f'<inertial pos="{_numbers(parts.center)}" mass="{parts.mass:.9g}" '
            f'fullinertia="{_numbers(full)}"/>')


def table_mjcf(table: TableSpec) -> str:
    """The table's static box."""
    half = np.array(table.size) / 2.0
    center = [table.center[0], table.center[1], table.top_height - half[2]]
    return (f'<geom name="table" type="box" group="{TABLE_GROUP}" size="{_numbers(half)}" '
            f'pos="{_numbers(center)}" friction="{table.lateral_friction:.9g} 0 0" '
            'rgba="0.75 0.7 0.6 1"/>')


def hand_contact_time_constant(hand: HandModel) -> float | None:
    """The time constant of ``hand``'s contacts with the object once it has closed, seconds:
    :data:`DESCRIBED_CONTACT_TIME_CONSTANT` for a described hand (:func:`scene_mjcf`),
    ``None`` (MuJoCo's default) for the paper's hand."""
    return None if isinstance(hand, HandSpec) else DESCRIBED_CONTACT_TIME_CONSTANT


def scene_mjcf(hand: HandModel, tactile: TactileSpec, parts: ObjectParts, table: TableSpec,
               physics: MujocoPhysics, object_position: np.ndarray, object_rotation: np.ndarray,
               palm_position: np.ndarray) -> str:
    """The whole world as one MJCF document: table, object at its pose, hand at the palm
    position, the weld holding the palm, the closing actuators and Bullet's friction rule.

    A described hand (:mod:`graspbo.engines.mujoco.described`) presses with its effort limits
    (tens of newtons on a finger of 0.1 kg): its contacts with the object get the stiff time
    constant (:data:`DESCRIBED_CONTACT_TIME_CONSTANT`), or MuJoCo's default soft contact would
    let a pad sink centimetres into the object.
    """
    if isinstance(hand, HandSpec):
        hand_assets, hand_body = "", hand_mjcf(hand, tactile, palm_position)
    else:
        hand_assets, hand_body = described_hand_mjcf(hand, tactile, palm_position)
    assets, body = object_mjcf(parts, object_inertia(parts),
                               parts.friction * hand.lateral_friction, object_position,
                               object_rotation, hand_contact_time_constant(hand))
    assets += hand_assets
    table_friction = parts.friction * table.lateral_friction
    pairs = "".join(f'<pair geom1="table" geom2="{OBJECT}_{i}" '
                    f'friction="{table_friction:.9g} {table_friction:.9g} 0 0 0"/>'
                    for i in range(len(parts.parts)))
    return (
        '<mujoco model="graspbo">'
        '<compiler angle="radian" autolimits="true"/>'
        f'<option timestep="{physics.time_step:.9g}" gravity="0 0 {-physics.gravity:.9g}" '
        f'integrator="implicitfast" cone="elliptic" impratio="{physics.impratio:.9g}" '
        f'noslip_iterations="{physics.noslip_iterations:d}"/>'
        '<visual><global offwidth="1280" offheight="960"/></visual>'
        f"<asset>{assets}</asset>"
        '<worldbody><light pos="0 0 3" dir="0 0 -1" directional="true"/>'
        f"{table_mjcf(table)}{body}{hand_body}</worldbody>"
        f'<equality><weld body1="{PALM}" body2="{PALM_TARGET}" relpose="0 0 0 1 0 0 0" '
        f'solref="{STIFF_TIME_CONSTANT:.9g} 1"/>{couplings_mjcf(hand)}</equality>'
        f"<contact>{pairs}</contact>"
        f"{actuators_mjcf(hand)}"
        "</mujoco>"
    )


__all__ = [
    "DESCRIBED_CONTACT_TIME_CONSTANT",
    "HAND_GROUP",
    "OBJECT",
    "OBJECT_GROUP",
    "OVERLAP_EASE_TIME",
    "OVERLAP_TIME_CONSTANT",
    "PALM",
    "PALM_TARGET",
    "STIFF_TIME_CONSTANT",
    "TABLE_GROUP",
    "TAXEL_GROUP",
    "MujocoPhysics",
    "actuators_mjcf",
    "closure_gains",
    "couplings_mjcf",
    "hand_contact_time_constant",
    "hand_mjcf",
    "object_inertia",
    "object_mjcf",
    "scene_mjcf",
    "table_mjcf",
]
