"""The generated hand: spec validation, URDF structure loaded in PyBullet, preshape geometry."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand.urdf import hand_urdf
from graspbo.sim.hand_body import load_hand


@pytest.fixture()
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def test_finger_length_is_sum_of_phalanges() -> None:
    spec = HandSpec(proximal_length=0.06, distal_length=0.04)
    assert spec.finger_length == pytest.approx(0.10)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"stiffness": 0.0}, "stiffness"),
        ({"torque_limit": -1.0}, "torque_limit"),
        ({"preshape": (-1.0, 0.0)}, "preshape"),
        ({"proximal_limits": (1.0, 0.0)}, "proximal_limits"),
        ({"palm_size": (0.09, 0.0, 0.02)}, "palm_size"),
    ],
)
def test_bad_spec_is_rejected_with_the_field_named(changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        HandSpec().with_changes(**changes)


def test_loaded_hand_matches_spec(client: int) -> None:
    spec = HandSpec()
    hand = load_hand(client, spec, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    assert p.getNumJoints(hand.body, physicsClientId=client) == spec.n_joints
    for joint, name in enumerate(spec.joint_names):
        info = p.getJointInfo(hand.body, joint, physicsClientId=client)
        assert info[1].decode() == name
        assert info[2] == p.JOINT_REVOLUTE
        assert info[8] == pytest.approx(spec.lower_limits[joint])
        assert info[9] == pytest.approx(spec.upper_limits[joint])
    masses = [p.getDynamicsInfo(hand.body, link, physicsClientId=client)[0]
              for link in [-1, *hand.joints]]
    expected = spec.palm_mass + spec.n_fingers * (spec.proximal_mass + spec.distal_mass)
    assert sum(masses) == pytest.approx(expected)
    np.testing.assert_allclose(hand.joint_angles(), spec.preshape_angles, atol=1e-12)


def test_fingertips_at_zero_angles_lie_finger_length_along_palm_normal(client: int) -> None:
    spec = HandSpec()
    # Palm facing world -y: the palm frame's +z maps to world -y.
    orientation = p.getQuaternionFromEuler([np.pi / 2, 0.0, 0.0])
    hand = load_hand(client, spec, np.array([0.1, 0.2, 0.3]), np.array(orientation))
    hand.reset_joints(np.zeros(spec.n_joints))
    rotation = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    for finger, link in zip(spec.fingers, spec.distal_links, strict=True):
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=client)
        tip_local = np.array([0.0, 0.0, spec.distal_length])
        link_rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        tip_world = np.array(state[4]) + link_rotation @ tip_local
        expected = np.array([0.1, 0.2, 0.3]) + rotation @ np.array(
            [finger.base[0], finger.base[1], spec.finger_length])
        np.testing.assert_allclose(tip_world, expected, atol=1e-9)


def test_positive_flexion_moves_fingertips_toward_palm_centre(client: int) -> None:
    spec = HandSpec()
    hand = load_hand(client, spec, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    distances = []
    for angle in (0.0, 0.5):
        hand.reset_joints(np.full(spec.n_joints, angle))
        tips = [np.array(p.getLinkState(hand.body, link, computeForwardKinematics=1,
                                        physicsClientId=client)[4])
                for link in spec.distal_links]
        distances.append([abs(tip[0]) for tip in tips])
    assert all(closed < open_ for open_, closed in zip(*distances, strict=True))


def test_urdf_is_deterministic_text() -> None:
    assert hand_urdf(HandSpec()) == hand_urdf(HandSpec())
    assert hand_urdf(HandSpec()) != hand_urdf(HandSpec(distal_length=0.05))


@pytest.mark.parametrize("preshape", [(-0.5, 0.0), (-0.3, 0.4), (0.0, 0.0)])
def test_open_reach_is_the_preshaped_fingertips_depth_below_the_palm(
        client: int, preshape: tuple[float, float]) -> None:
    spec = HandSpec(preshape=preshape)
    position = np.array([0.1, -0.2, 0.3])
    orientation = np.array(p.getQuaternionFromEuler([0.4, -1.1, 2.0]))
    hand = load_hand(client, spec, position, orientation)
    normal = np.array(p.getMatrixFromQuaternion(orientation)).reshape(3, 3)[:, 2]
    depths = []
    for link in spec.distal_links:
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=client)
        link_rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        tip = np.array(state[4]) + link_rotation @ np.array([0.0, 0.0, spec.distal_length])
        depths.append(float((tip - position) @ normal))
    assert max(depths) == pytest.approx(spec.open_reach, abs=1e-6)  # PyBullet: float32
    assert spec.open_reach <= spec.finger_length + 1e-12
