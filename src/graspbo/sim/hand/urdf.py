"""The hand's URDF, generated from a :class:`~graspbo.sim.hand.spec.HandSpec`: a palm box and two
box phalanges per finger (link and joint frames as in :mod:`graspbo.sim.hand.spec`)."""

from __future__ import annotations

import hashlib
from pathlib import Path

from graspbo.files import atomic_write
from graspbo.sim import urdf
from graspbo.sim.hand.spec import PHALANGES, HandSpec

#: Flexion axis of every finger joint, in the joint frame.
FLEXION_AXIS = (0.0, -1.0, 0.0)
#: Velocity limit written for the finger joints, rad/s.
JOINT_VELOCITY = 10.0


def _box_inertia(mass: float, size: tuple[float, float, float]) -> tuple[float, float, float]:
    x, y, z = size
    return (
        mass * (y * y + z * z) / 12.0,
        mass * (x * x + z * z) / 12.0,
        mass * (x * x + y * y) / 12.0,
    )


def _box_link(name: str, size: tuple[float, float, float], center: tuple[float, float, float],
              mass: float, rgba: str, armature: float = 0.0,
              inertial_center: tuple[float, float, float] | None = None) -> str:
    ixx, iyy, izz = _box_inertia(mass, size)
    # The armature is added to all three axes (it includes the flexion axis, y): adding it to one
    # axis alone would break the triangle inequality of an inertia tensor.
    diagonal = (ixx + armature, iyy + armature, izz + armature)
    shape = urdf.origin(center) + urdf.box(size)
    return urdf.link(name, [
        urdf.inertial(mass, diagonal, center if inertial_center is None else inertial_center),
        urdf.visual(shape, urdf.material(f"{name}_colour", rgba)),
        urdf.collision(shape),
    ])


def _finger_joint(name: str, parent: str, xyz: tuple[float, float, float], yaw: float,
                  limits: tuple[float, float], effort: float) -> str:
    return urdf.revolute_joint(name, parent, name, xyz, (0.0, 0.0, yaw), FLEXION_AXIS, limits,
                               effort, JOINT_VELOCITY)


def hand_urdf(spec: HandSpec) -> str:
    """The hand as URDF text.

    Parameters
    ----------
    spec : HandSpec
        Dimensions, masses and limits.

    Returns
    -------
    str
        A URDF whose joint order is :attr:`HandSpec.joint_names`.
    """
    px, py, pt = spec.palm_size
    w, t = spec.finger_width, spec.finger_thickness
    # The palm's inertial frame is put at the palm frame, so that PyBullet's base pose (which is
    # the inertial frame's) is the palm pose of the convention; the palm is held by a
    # constraint, so the 10 mm shift of its centre of mass does not matter.
    parts = [_box_link("palm", (px, py, pt), (0.0, 0.0, -pt / 2.0), spec.palm_mass,
                       "0.35 0.35 0.4 1", inertial_center=(0.0, 0.0, 0.0))]
    for finger in spec.fingers:
        effort = spec.torque_limit * finger.strength
        proximal, distal = (f"{finger.name}_{phalanx}" for phalanx in PHALANGES)
        lp, ld = spec.proximal_length, spec.distal_length
        parts.append(_finger_joint(proximal, "palm", (*finger.base, 0.0), finger.outward,
                                   spec.proximal_limits, effort))
        parts.append(_box_link(proximal, (t, w, lp), (0.0, 0.0, lp / 2.0), spec.proximal_mass,
                               "0.55 0.55 0.6 1", spec.joint_armature))
        parts.append(_finger_joint(distal, proximal, (0.0, 0.0, lp), 0.0, spec.distal_limits,
                                   effort))
        parts.append(_box_link(distal, (t, w, ld), (0.0, 0.0, ld / 2.0), spec.distal_mass,
                               "0.2 0.5 0.8 1", spec.joint_armature))
    return urdf.robot("graspbo_hand", parts)


def write_hand_urdf(spec: HandSpec, directory: Path) -> Path:
    """Write :func:`hand_urdf` into ``directory`` under a name unique to the spec; return it."""
    text = hand_urdf(spec)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = Path(directory) / f"graspbo_hand_{digest}.urdf"
    if not path.exists():
        atomic_write(path, text)
    return path
