"""A hand in a PyBullet client: joint access and the constraint holding the palm.

The generated CLASH's base link is its palm frame; a described hand's palm frame is a frame of
its root link (:attr:`graspbo.robots.hand.DescribedHand.palm`), and PyBullet poses a base by its
centre of mass, so the body keeps the palm frame's place in that frame (``palm_offset``) and
every palm pose goes through it.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.robots.hand import DescribedHand
from graspbo.robots.urdf_tree import RobotDescriptionError
from graspbo.sim.bullet import JOINT_NAME
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.console import redirect_fd
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand.urdf import write_hand_urdf
from graspbo.transforms import invert_transform, matrix_to_quaternion, pose_transform


@dataclass
class HandBody:
    """A hand body in one PyBullet client.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    body : int
        Body id of the hand (its base link, index -1, is the palm).
    spec : HandModel
        The hand the body was loaded from; joint ``j`` of the body is ``spec.joint_names[j]``.
    palm_offset : ndarray or None
        The palm frame in the base's centre-of-mass frame, (4, 4); ``None``: they are one
        frame (the generated hand).
    """

    client: int
    body: int
    spec: HandModel
    palm_offset: np.ndarray | None = None

    @property
    def joints(self) -> list[int]:
        """PyBullet joint indices of the finger joints (all of the body's joints)."""
        return list(range(self.spec.n_joints))

    def joint_angles(self) -> np.ndarray:
        """Finger joint angles, radians, shape (n_joints,)."""
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([state[0] for state in states])

    def joint_velocities(self) -> np.ndarray:
        """Finger joint velocities, rad/s, shape (n_joints,)."""
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([state[1] for state in states])

    def reset_joints(self, angles: np.ndarray) -> None:
        """Teleport the finger joints to ``angles`` at rest."""
        for joint, angle in zip(self.joints, angles, strict=True):
            p.resetJointState(self.body, joint, float(angle), 0.0, physicsClientId=self.client)

    def reset_palm(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Teleport the palm frame to a world pose, at rest."""
        if self.palm_offset is not None:
            base = pose_transform(position, orientation) @ invert_transform(self.palm_offset)
            position, orientation = base[:3, 3], matrix_to_quaternion(base[:3, :3])
        p.resetBasePositionAndOrientation(
            self.body, list(map(float, position)), list(map(float, orientation)),
            physicsClientId=self.client,
        )
        p.resetBaseVelocity(self.body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
                            physicsClientId=self.client)

    def palm_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion (x, y, z, w) of the palm frame."""
        position, orientation = p.getBasePositionAndOrientation(self.body,
                                                                physicsClientId=self.client)
        if self.palm_offset is None:
            return np.array(position), np.array(orientation)
        palm = pose_transform(position, orientation) @ self.palm_offset
        return palm[:3, 3], matrix_to_quaternion(palm[:3, :3])

    def disable_velocity_motors(self) -> None:
        """Switch off PyBullet's default velocity motors so that torque control acts alone."""
        p.setJointMotorControlArray(
            self.body, self.joints, p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self.joints), forces=[0.0] * len(self.joints),
            physicsClientId=self.client,
        )


def load_hand(client: int, spec: HandModel, position: np.ndarray,
              orientation: np.ndarray) -> HandBody:
    """Load the hand at a palm pose and set up its links.

    The generated hand's URDF is written from its spec; a described hand's is its
    description's part, loaded with its fixed links merged into their moving parents (so body
    link ``j`` is hand joint ``j``'s child). The hand gets its inertias from the URDF, friction
    anchors and ``spec.lateral_friction`` on every link, the preshape and disabled velocity
    motors.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    spec : HandModel
        The hand to load.
    position, orientation : ndarray
        Palm frame pose in the world, quaternion (x, y, z, w).

    Returns
    -------
    HandBody

    Raises
    ------
    RobotDescriptionError
        A described hand's body does not have the joints of its description, in its order.
    """
    flags = p.URDF_USE_INERTIA_FROM_FILE
    if isinstance(spec, DescribedHand):
        urdf, flags = spec.urdf, flags | p.URDF_MERGE_FIXED_LINKS
    else:
        urdf = _generated_urdf(spec)
    with redirect_fd(1):  # PyBullet prints every link it merges
        body = p.loadURDF(str(urdf), list(map(float, position)), list(map(float, orientation)),
                          flags=flags, physicsClientId=client)
    hand = HandBody(client, body, spec)
    if isinstance(spec, DescribedHand):
        _check_joints(hand)
        inertial = p.getDynamicsInfo(body, -1, physicsClientId=client)
        com = pose_transform(inertial[3], inertial[4])  # the base's inertial frame in its link
        hand.palm_offset = invert_transform(com) @ spec.palm
        hand.reset_palm(position, orientation)
    for link in [-1, *hand.joints]:
        # The friction anchor is what stops the slow creep of a loaded contact.
        p.changeDynamics(body, link, lateralFriction=spec.lateral_friction, frictionAnchor=1,
                         linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                         physicsClientId=client)
    hand.reset_joints(spec.preshape_angles)
    hand.disable_velocity_motors()
    for joint, followed, ratio, offset in spec.couplings:
        couple_joints(hand, joint, followed, ratio, offset)
    return hand


#: A coupling holds against this many times the effort limit of the joint it follows (a
#: linkage or a gear is as rigid as the drive's own transmission, or more).
COUPLING_FORCE_FACTOR = 10.0
#: The share of a coupling's error corrected per step. PyBullet's default left a Panda
#: finger following the other 0.56 mm behind under its 70 N drive against a box; at 0.8,
#: 0.01 mm (0.2: 0.03 mm).
COUPLING_ERP = 0.8


def couple_joints(hand: HandBody, joint: int, followed: int, ratio: float,
                  offset: float) -> int:
    """Hold hand joint ``joint`` at ``ratio q_followed + offset`` by a gear constraint; its id.

    PyBullet's gear keeps ``q_parent + gearRatio q_child`` at its target, so the followed
    joint's link is the parent, with ``gearRatio = -1 / ratio`` and target ``-offset / ratio``.
    """
    spec = hand.spec
    constraint = p.createConstraint(hand.body, followed, hand.body, joint, p.JOINT_GEAR,
                                    [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
                                    physicsClientId=hand.client)
    force = COUPLING_FORCE_FACTOR * float(spec.effort_limits[followed]) * max(1.0, 1 / abs(ratio))
    p.changeConstraint(constraint, gearRatio=-1.0 / ratio, relativePositionTarget=-offset / ratio,
                       maxForce=force, erp=COUPLING_ERP, physicsClientId=hand.client)
    return constraint


def _generated_urdf(spec: HandSpec) -> Path:
    """The generated hand's URDF, in the cache (or a temporary directory)."""
    try:
        return write_hand_urdf(spec, cache_dir() / "hands")
    except OSError:
        return write_hand_urdf(spec, Path(tempfile.mkdtemp(prefix="graspbo_hand_")))


def _check_joints(hand: HandBody) -> None:
    """Raise unless the loaded body's joints are the described hand's, in its order."""
    count = p.getNumJoints(hand.body, physicsClientId=hand.client)
    names = tuple(p.getJointInfo(hand.body, j, physicsClientId=hand.client)[JOINT_NAME].decode()
                  for j in range(count))
    if names != hand.spec.joint_names:
        raise RobotDescriptionError(f"the loaded hand has joints {list(names)}, its description "
                                    f"{list(hand.spec.joint_names)}")


def hold_palm(hand: HandBody, position: np.ndarray, orientation: np.ndarray) -> int:
    """Create the world constraint that holds the palm at a pose; return its id."""
    if hand.palm_offset is None:
        return p.createConstraint(
            hand.body, -1, -1, -1, p.JOINT_FIXED, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
            list(map(float, position)), childFrameOrientation=list(map(float, orientation)),
            physicsClientId=hand.client,
        )
    offset = hand.palm_offset
    return p.createConstraint(
        hand.body, -1, -1, -1, p.JOINT_FIXED, [0.0, 0.0, 0.0], offset[:3, 3].tolist(),
        list(map(float, position)),
        parentFrameOrientation=matrix_to_quaternion(offset[:3, :3]).tolist(),
        childFrameOrientation=list(map(float, orientation)), physicsClientId=hand.client,
    )


def move_palm(hand: HandBody, constraint: int, position: np.ndarray,
              orientation: np.ndarray) -> None:
    """Drive the holding constraint to a new palm pose (force-limited by the spec)."""
    p.changeConstraint(
        constraint, list(map(float, position)), list(map(float, orientation)),
        maxForce=hand.spec.base_max_force, physicsClientId=hand.client,
    )
