"""The Panda's forward kinematics, as the description makes it, against PyBullet's own.

The reference is PyBullet loading the ORIGINAL ``franka_panda/panda.urdf`` of ``pybullet_data``
(the whole robot, fingers included, none of graspbo's URDF parts): its world frame of the link
``panda_hand`` composed with the description's palm frame must be where our NumPy chain of the
extracted arm part puts the palm, at random configurations inside the URDF's limits; and the
described arm's IK reaches palm poses of the original URDF, as the original URDF confirms.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data
import pytest

from graspbo.robots import DescribedHand, describe_robot
from graspbo.sim.arm.robot import Arm
from graspbo.sim.robot_parts import robot_arm
from graspbo.sim.world import TableSpec

PANDA_URDF = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))


def _pose(position, orientation) -> np.ndarray:
    """A (4, 4) transform from a PyBullet position and quaternion (x, y, z, w)."""
    frame = np.eye(4)
    frame[:3, :3] = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    frame[:3, 3] = position
    return frame


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """The rotation angle between two rotation matrices, radians."""
    cosine = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


@pytest.fixture
def client() -> Iterator[int]:
    client = p.connect(p.DIRECT)
    try:
        yield client
    finally:
        p.disconnect(client)


def test_described_fk_equals_pybullet_on_the_original_urdf(client: int) -> None:
    description = describe_robot("panda")
    spec = robot_arm(description)
    table = TableSpec()
    arm = Arm(client, spec, table, 0.0)  # the palm thickness is not used with a palm frame
    palm_in_hand = DescribedHand.from_description(description).palm

    # The reference: the original URDF, loaded by PyBullet at the same base pose.
    base = spec.base_transform(table)
    yaw = float(np.arctan2(base[1, 0], base[0, 0]))  # the mount turns the base about z only
    np.testing.assert_allclose(base[:3, :3], [[np.cos(yaw), -np.sin(yaw), 0.0],
                                              [np.sin(yaw), np.cos(yaw), 0.0],
                                              [0.0, 0.0, 1.0]], atol=1e-12)
    quaternion = p.getQuaternionFromEuler([0.0, 0.0, yaw])
    robot = p.loadURDF(str(PANDA_URDF), base[:3, 3].tolist(), quaternion, useFixedBase=True,
                       physicsClientId=client)
    # The base link's frame (PyBullet reports the base's inertial frame) is where we put it.
    com = _pose(*p.getBasePositionAndOrientation(robot, physicsClientId=client))
    inertial = p.getDynamicsInfo(robot, -1, physicsClientId=client)
    link0 = com @ np.linalg.inv(_pose(inertial[3], inertial[4]))
    np.testing.assert_allclose(link0, base, atol=1e-9)

    infos = [p.getJointInfo(robot, j, physicsClientId=client)
             for j in range(p.getNumJoints(robot, physicsClientId=client))]
    joint_index = {info[1].decode(): info[0] for info in infos}
    hand_link = next(info[0] for info in infos if info[12].decode() == "panda_hand")
    arm_joints = [joint_index[name] for name in ARM_JOINTS]
    lower = np.array([infos[j][8] for j in arm_joints])
    upper = np.array([infos[j][9] for j in arm_joints])
    assert np.all(upper > lower)

    rng = np.random.default_rng(20260101)
    configurations = rng.uniform(lower, upper, (20, 7))
    ours = arm.palm_frames(configurations)
    assert ours.shape == (20, 4, 4)
    for q, palm in zip(configurations, ours, strict=True):
        for joint, angle in zip(arm_joints, q, strict=True):
            p.resetJointState(robot, joint, float(angle), 0.0, physicsClientId=client)
        state = p.getLinkState(robot, hand_link, computeForwardKinematics=1,
                               physicsClientId=client)
        expected = _pose(state[4], state[5]) @ palm_in_hand
        assert np.linalg.norm(palm[:3, 3] - expected[:3, 3]) < 1e-6, q
        assert _angle(palm[:3, :3], expected[:3, :3]) < 1e-6, q
        # PyBullet's FK of the extracted arm part agrees too.
        arm.set_joints(q)
        loaded = arm.palm_frame()
        assert np.linalg.norm(loaded[:3, 3] - expected[:3, 3]) < 1e-6, q
        assert _angle(loaded[:3, :3], expected[:3, :3]) < 1e-6, q


def test_the_palm_is_where_the_fingers_leave_the_hand() -> None:
    """The description's palm frame sits on the finger joints' origin in ``panda_hand`` (the
    URDF's own figure: both finger joints at xyz 0 0 0.0584), its +z the hand's +z."""
    palm = DescribedHand.from_description(describe_robot("panda")).palm
    np.testing.assert_allclose(palm[:3, 3], [0.0, 0.0, 0.0584], atol=1e-12)
    np.testing.assert_allclose(palm[:3, :3], np.eye(3), atol=1e-12)


def test_ik_reaches_palm_poses_the_original_urdf_reaches(client: int) -> None:
    """Palm poses of the original URDF at random configurations are reached by the described
    arm's IK, and the original URDF at the IK's answer puts its palm there too."""
    description = describe_robot("panda")
    spec = robot_arm(description)
    table = TableSpec()
    arm = Arm(client, spec, table, 0.0)
    palm_in_hand = DescribedHand.from_description(description).palm
    base = spec.base_transform(table)
    yaw = float(np.arctan2(base[1, 0], base[0, 0]))
    robot = p.loadURDF(str(PANDA_URDF), base[:3, 3].tolist(),
                       p.getQuaternionFromEuler([0.0, 0.0, yaw]), useFixedBase=True,
                       physicsClientId=client)
    infos = [p.getJointInfo(robot, j, physicsClientId=client)
             for j in range(p.getNumJoints(robot, physicsClientId=client))]
    joints = [next(info[0] for info in infos if info[1].decode() == name) for name in ARM_JOINTS]
    hand_link = next(info[0] for info in infos if info[12].decode() == "panda_hand")
    lower = np.array([infos[j][8] for j in joints])
    upper = np.array([infos[j][9] for j in joints])

    def original_palm(q: np.ndarray) -> np.ndarray:
        for joint, angle in zip(joints, q, strict=True):
            p.resetJointState(robot, joint, float(angle), 0.0, physicsClientId=client)
        state = p.getLinkState(robot, hand_link, computeForwardKinematics=1,
                               physicsClientId=client)
        return _pose(state[4], state[5]) @ palm_in_hand

    rng = np.random.default_rng(7)
    # Away from the limits, where a random configuration is a well-conditioned pose.
    middle, half = (lower + upper) / 2, (upper - lower) / 2
    for q in rng.uniform(middle - 0.6 * half, middle + 0.6 * half, (5, 7)):
        target = original_palm(q)
        solution = arm.solve_ik(target)
        assert solution is not None, q
        assert np.all(solution.q >= lower - 1e-9) and np.all(solution.q <= upper + 1e-9)
        reached = original_palm(solution.q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) < spec.position_tolerance
        assert _angle(reached[:3, :3], target[:3, :3]) < spec.angle_tolerance
