"""The arm in the MuJoCo model: the KUKA iiwa (or a described robot's arm part, written by
:func:`graspbo.sim.robot_parts.robot_arm`) compiled from the URDF PyBullet loads, on its
pedestal beside the table, the hand's palm welded to its flange.

The arm is ``ArmSpec.urdf`` as MuJoCo compiles it (facts/mujoco.md: ``kuka_iiwa/model.urdf``
compiles as it is), placed at :meth:`ArmSpec.base_transform`; the pedestal is the box
:class:`graspbo.sim.arm.robot.Arm` stands on (``ArmSpec.pedestal_size``, 0.6 m high under the
base) and counts as workbench. The palm is welded to the last link at
:meth:`ArmSpec.palm_mount` (the palm's back on the flange face, as the PyBullet arm mount
bolts it), and the two do not collide, nor do adjacent links (as in PyBullet); the weld
holding the free hand's palm at its mocap target is switched off. Every arm joint is a
position servo of the PyBullet mount's force limit, critically damped; the arm's links are
gravity compensated as the palm is, so the servos carry the grasp, not the arm's own weight;
each joint has a rotor inertia (:data:`ARM_JOINT_ARMATURE`) that keeps its servo stable at the
step.
"""

from __future__ import annotations

import mujoco
import numpy as np

from graspbo.engines.mujoco.mjcf import PALM, STIFF_TIME_CONSTANT
from graspbo.sim.arm.kinematics import SerialChain
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.mounts import ARM_JOINT_FORCE
from graspbo.sim.world import TableSpec
from graspbo.transforms import matrix_to_quaternion

#: Prefix of the arm's bodies, joints and geoms in the scene.
ARM_PREFIX = "arm_"
#: Name of the pedestal geom.
PEDESTAL = "pedestal"
#: Height of the pedestal under the arm's base, metres (the PyBullet arm's).
PEDESTAL_HEIGHT = 0.6
#: Joint error at which an arm servo pushes with its full force, radians: the servo's
#: stiffness is the force limit over it, 3,000 N·m/rad (PyBullet's position servo pushes at its
#: limit as soon as it is off target, facts/sim.md 2.1). Stiffer servos are not stable at the
#: 2 ms step once the fingers load the palm (measured on a chips can top grasp, before the
#: joints had :data:`ARM_JOINT_ARMATURE`: at 30,000 N·m/rad the palm's angular speed grows from
#: 0.02 to 7 rad/s within 0.35 s of closing and the can is thrown; 10,000 holds): this keeps a
#: factor 3 from that.
SERVO_FULL_FORCE_ERROR = 0.1
#: Rotor inertia reflected through each arm joint's gearbox, kg·m² (MuJoCo's joint
#: ``armature``; the order of a geared arm joint's, and the value MuJoCo Menagerie's Franka
#: Panda gives every arm joint). The URDF has none, and without it the wrist joint moves only
#: its link and the hand (0.004 kg·m² for the iiwa with the default hand): its servo's natural
#: frequency times the 2 ms step is then 1.7, close to the explicit limit of 2, and a grasp
#: that loads the palm sets the wrist ringing until the object is thrown (measured on a power
#: drill answer that lifts in MuJoCo with the free hand). With it that product is at most 0.34
#: on every joint.
ARM_JOINT_ARMATURE = 0.1


def wxyz(rotation: np.ndarray) -> np.ndarray:
    """MuJoCo's (w, x, y, z) quaternion of a rotation matrix."""
    x, y, z, w = matrix_to_quaternion(rotation)
    return np.array([w, x, y, z])


def add_arm(spec: mujoco.MjSpec, arm: ArmSpec, joint_names: tuple[str, ...],
            table: TableSpec, palm_thickness: float) -> None:
    """Add the arm, its pedestal, the palm's weld to the flange and the arm's servos to the
    scene's ``spec`` (which holds the free hand, its palm at its mocap weld).

    Parameters
    ----------
    spec : mujoco.MjSpec
        The scene, before it is compiled.
    arm : ArmSpec
        The arm and its mount.
    joint_names : tuple of str
        The arm's chain joints, base to flange (:attr:`SerialChain.joint_names`).
    table : TableSpec
        The workbench the arm stands beside.
    palm_thickness : float
        The hand's palm thickness, metres (sets the flange-to-palm transform).
    """
    robot = mujoco.MjSpec.from_file(str(arm.urdf_path))
    base = arm.base_transform(table)
    frame = spec.worldbody.add_frame(pos=base[:3, 3], quat=wxyz(base[:3, :3]))
    frame.attach_body(robot.worldbody.first_body(), ARM_PREFIX, "")
    flange = ""
    for body in spec.bodies:
        if body.name.startswith(ARM_PREFIX):
            body.gravcomp = 1.0
            for joint in body.joints:
                joint.armature = ARM_JOINT_ARMATURE
            if any(joint.name == ARM_PREFIX + joint_names[-1] for joint in body.joints):
                flange = body.name
            if body.parent.name.startswith(ARM_PREFIX):
                # adjacent links touch at their joint (MuJoCo's own parent filter leaves out
                # the base link, which is welded to the world)
                spec.add_exclude(bodyname1=body.parent.name, bodyname2=body.name)
    half = [arm.pedestal_size[0] / 2, arm.pedestal_size[1] / 2, PEDESTAL_HEIGHT / 2]
    spec.worldbody.add_geom(name=PEDESTAL, type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                            pos=base[:3, 3] - np.array([0.0, 0.0, PEDESTAL_HEIGHT / 2]),
                            rgba=[0.3, 0.3, 0.32, 1.0])
    for equality in spec.equalities:
        if equality.type == mujoco.mjtEq.mjEQ_WELD:
            equality.active = False  # the free hand's weld to its mocap target
    mount = arm.palm_mount(palm_thickness)
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY,
                      name1=flange, name2=PALM,
                      data=[0.0, 0.0, 0.0, *mount[:3, 3], *wxyz(mount[:3, :3]), 1.0, 0.0],
                      solref=[STIFF_TIME_CONSTANT, 1.0])
    spec.add_exclude(bodyname1=flange, bodyname2=PALM)
    stiffness = ARM_JOINT_FORCE / SERVO_FULL_FORCE_ERROR
    for name in joint_names:
        actuator = spec.add_actuator(name=ARM_PREFIX + name, target=ARM_PREFIX + name,
                                     trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=stiffness, dampratio=1.0)
        actuator.forcelimited = True
        actuator.forcerange = [-ARM_JOINT_FORCE, ARM_JOINT_FORCE]


def arm_scene_model(text: str, arm: ArmSpec, table: TableSpec,
                    palm_thickness: float) -> mujoco.MjModel:
    """The compiled scene of the MJCF ``text`` (the free hand's) with the arm added."""
    spec = mujoco.MjSpec.from_string(text)
    add_arm(spec, arm, SerialChain.from_urdf(arm.urdf_path).joint_names, table, palm_thickness)
    return spec.compile()


def flange_id(model: mujoco.MjModel, arm: ArmSpec) -> int:
    """Body id of the arm's last (flange) link in a compiled scene."""
    last = SerialChain.from_urdf(arm.urdf_path).joint_names[-1]
    return int(model.jnt_bodyid[model.joint(ARM_PREFIX + last).id])


def put_palm_on_flange(model: mujoco.MjModel, data: mujoco.MjData, flange: int,
                       mount: np.ndarray) -> None:
    """Move the free palm to where the weld holds it on the flange (body id ``flange``; the
    palm frame is ``mount`` (4, 4) in the flange's frame) of the arm as it is now."""
    mujoco.mj_kinematics(model, data)
    rotation = data.xmat[flange].reshape(3, 3)
    address = model.joint(PALM).qposadr[0]
    data.qpos[address:address + 3] = data.xpos[flange] + rotation @ mount[:3, 3]
    data.qpos[address + 3:address + 7] = wxyz(rotation @ mount[:3, :3])
    mujoco.mj_kinematics(model, data)


__all__ = ["ARM_JOINT_ARMATURE", "ARM_PREFIX", "PEDESTAL", "add_arm", "arm_scene_model",
           "flange_id", "put_palm_on_flange", "wxyz"]
