"""The generated hand in a PyBullet client: joint access and the constraint holding the palm."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand.urdf import write_hand_urdf


@dataclass
class HandBody:
    """A hand body in one PyBullet client.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    body : int
        Body id of the hand (its base link, index -1, is the palm).
    spec : HandSpec
        The spec the hand was generated from; joint ``j`` of the body is
        ``spec.joint_names[j]``.
    """

    client: int
    body: int
    spec: HandSpec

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
        return np.array(position), np.array(orientation)

    def disable_velocity_motors(self) -> None:
        """Switch off PyBullet's default velocity motors so that torque control acts alone."""
        p.setJointMotorControlArray(
            self.body, self.joints, p.VELOCITY_CONTROL,
            targetVelocities=[0.0] * len(self.joints), forces=[0.0] * len(self.joints),
            physicsClientId=self.client,
        )


def load_hand(client: int, spec: HandSpec, position: np.ndarray,
              orientation: np.ndarray) -> HandBody:
    """Generate the hand's URDF, load it at a palm pose and set up its links.

    The hand gets its inertias from the URDF (they include the joint armature), friction
    anchors and ``spec.lateral_friction`` on every link, the preshape and disabled velocity
    motors.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    spec : HandSpec
        The hand to build.
    position, orientation : ndarray
        Palm frame pose in the world, quaternion (x, y, z, w).

    Returns
    -------
    HandBody
    """
    try:
        directory = cache_dir() / "hands"
        urdf = write_hand_urdf(spec, directory)
    except OSError:
        urdf = write_hand_urdf(spec, Path(tempfile.mkdtemp(prefix="graspbo_hand_")))
    body = p.loadURDF(
        str(urdf), list(map(float, position)), list(map(float, orientation)),
        flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client,
    )
    hand = HandBody(client, body, spec)
    for link in [-1, *hand.joints]:
        # The friction anchor is what stops the slow creep of a loaded contact.
        p.changeDynamics(body, link, lateralFriction=spec.lateral_friction, frictionAnchor=1,
                         linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                         physicsClientId=client)
    hand.reset_joints(spec.preshape_angles)
    hand.disable_velocity_motors()
    return hand


def hold_palm(hand: HandBody, position: np.ndarray, orientation: np.ndarray) -> int:
    """Create the world constraint that holds the palm at a pose; return its id."""
    return p.createConstraint(
        hand.body, -1, -1, -1, p.JOINT_FIXED, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0],
        list(map(float, position)), childFrameOrientation=list(map(float, orientation)),
        physicsClientId=hand.client,
    )


def move_palm(hand: HandBody, constraint: int, position: np.ndarray,
              orientation: np.ndarray) -> None:
    """Drive the holding constraint to a new palm pose (force-limited by the spec)."""
    p.changeConstraint(
        constraint, list(map(float, position)), list(map(float, orientation)),
        maxForce=hand.spec.base_max_force, physicsClientId=hand.client,
    )
