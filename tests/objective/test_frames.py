"""Poses in the object frame: independent transform, round trip, rigid-motion invariance."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from graspbo.objective import (
    PoseSpace,
    pose_from_dict,
    pose_from_frame,
    pose_in_frame,
    pose_to_dict,
)
from graspbo.outcome import GraspPose

seeds = st.integers(0, 2**32 - 1)


def _random_pose(rng: np.random.Generator) -> GraspPose:
    return GraspPose(
        position=rng.uniform(-1, 1, 3),
        orientation=Rotation.random(random_state=rng).as_quat(),
        stiffness=0.4,
        params={"roll": 0.1},
    )


def _same_rotation(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.isclose(abs(float(np.dot(a, b))), 1.0, atol=1e-12))


@settings(max_examples=100, deadline=None)
@given(seeds)
def test_object_frame_pose_matches_an_independent_transform(seed):
    rng = np.random.default_rng(seed)
    pose = _random_pose(rng)
    t = rng.uniform(-1, 1, 3)
    frame = Rotation.random(random_state=rng)
    local = pose_in_frame(pose, t, frame.as_quat())
    np.testing.assert_allclose(local.position, frame.inv().apply(pose.position - t), atol=1e-12)
    expected = (frame.inv() * Rotation.from_quat(pose.orientation)).as_quat()
    assert _same_rotation(local.orientation, expected)
    assert local.stiffness == pose.stiffness and local.params == pose.params
    back = pose_from_frame(local, t, frame.as_quat())
    np.testing.assert_allclose(back.position, pose.position, atol=1e-12)
    assert _same_rotation(back.orientation, pose.orientation)


@settings(max_examples=100, deadline=None)
@given(seeds)
def test_a_grasp_moved_with_its_object_keeps_its_object_frame_pose(seed):
    rng = np.random.default_rng(seed)
    pose = _random_pose(rng)
    t = rng.uniform(-1, 1, 3)
    frame = Rotation.random(random_state=rng)
    motion = Rotation.random(random_state=rng)
    shift = rng.uniform(-1, 1, 3)
    moved_pose = GraspPose(
        position=motion.apply(np.array(pose.position)) + shift,
        orientation=(motion * Rotation.from_quat(pose.orientation)).as_quat(),
    )
    moved_frame = motion * frame
    before = pose_in_frame(pose, t, frame.as_quat())
    after = pose_in_frame(moved_pose, motion.apply(t) + shift, moved_frame.as_quat())
    np.testing.assert_allclose(after.position, before.position, atol=1e-12)
    assert _same_rotation(after.orientation, before.orientation)


def test_a_decoded_pose_still_aims_at_the_centre_in_the_object_frame():
    rng = np.random.default_rng(11)
    object_position = np.array([0.3, -0.1, 0.05])
    object_frame = Rotation.from_euler("xyz", [0.2, -0.4, 1.1])
    center = object_position + object_frame.apply([0.0, 0.01, 0.02])
    space = PoseSpace(center - 0.05, center + 0.05, center, finger_length=0.095)
    for _ in range(20):
        pose = space.decode(space.space.from_unit(rng.uniform(size=4)))
        local = pose_in_frame(pose, object_position, object_frame.as_quat())
        local_center = object_frame.inv().apply(center - object_position)
        approach = local_center - local.position
        palm_z = Rotation.from_quat(local.orientation).apply([0.0, 0.0, 1.0])
        np.testing.assert_allclose(palm_z, approach / np.linalg.norm(approach), atol=1e-9)


def test_pose_record_round_trips_through_json():
    pose = _random_pose(np.random.default_rng(2))
    again = pose_from_dict(json.loads(json.dumps(pose_to_dict(pose))))
    np.testing.assert_array_equal(again.position, pose.position)
    np.testing.assert_allclose(again.orientation, pose.orientation, rtol=0, atol=1e-15)
    assert again.stiffness == pose.stiffness and again.params == pose.params
