"""The 4-D (and 5-D) grasp parameterization: box, aim, roll and degenerate positions.

Orientations are checked with scipy's Rotation, independently of the code's quaternion algebra.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from graspbo.objective import PoseSpace, aim_orientation

unit = st.floats(0.0, 1.0, allow_nan=False)
EX, EY, EZ = np.eye(3)


@st.composite
def pose_spaces(draw) -> PoseSpace:
    lower = np.array([draw(st.floats(-0.5, 0.5)) for _ in range(3)])
    size = np.array([draw(st.floats(0.01, 0.3)) for _ in range(3)])
    fraction = np.array([draw(unit) for _ in range(3)])
    finger = draw(st.floats(0.02, 0.15))
    return PoseSpace(lower, lower + size, lower + fraction * size, finger_length=finger)


def _axes(quaternion: np.ndarray) -> np.ndarray:
    """Palm x, y, z axes in the world frame (rows), from scipy."""
    return Rotation.from_quat(quaternion).as_matrix().T


def _angle_difference(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2.0 * math.pi))


@settings(max_examples=150, deadline=None)
@given(pose_spaces(), st.tuples(unit, unit, unit, unit))
def test_decode_covers_the_enlarged_box(space, u):
    finger = space.finger_length
    box_lower = space.bounds_lower - finger
    box_upper = space.bounds_upper + finger
    np.testing.assert_allclose(space.space.lower, [*box_lower, -math.pi], rtol=0, atol=1e-15)
    np.testing.assert_allclose(space.space.upper, [*box_upper, math.pi], rtol=0, atol=1e-15)
    # Any position of the enlarged box is reached (exactly), at any roll.
    target = box_lower + np.array(u[:3]) * (box_upper - box_lower)
    roll = -math.pi + 2 * math.pi * u[3]
    pose = space.decode([*target, roll])
    np.testing.assert_allclose(pose.position, target, rtol=0, atol=1e-12)
    expected = {"x": target[0], "y": target[1], "z": target[2], "roll": roll}
    assert pose.params == pytest.approx(expected)
    assert pose.stiffness is None


@settings(max_examples=200, deadline=None)
@given(pose_spaces(), st.tuples(unit, unit, unit, unit))
def test_palm_normal_points_at_the_centre_and_roll_is_recovered(space, u):
    x = space.space.from_unit(np.array(u))
    pose = space.decode(x)
    q = pose.orientation
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
    assert q[3] >= 0.0
    offset = space.center - pose.position
    distance = np.linalg.norm(offset)
    if distance < 1e-6:
        return  # degenerate position, covered by its own tests
    approach = offset / distance
    palm_x, palm_y, palm_z = _axes(q)
    np.testing.assert_allclose(palm_z, approach, atol=1e-9)
    np.testing.assert_allclose(np.cross(palm_x, palm_y), palm_z, atol=1e-9)  # right-handed
    horizontal = np.cross(EZ, approach)
    if np.linalg.norm(horizontal) < 1e-6:
        return  # directly above or below: roll reference is the fixed yaw-0 frame
    y0 = horizontal / np.linalg.norm(horizontal)
    x0 = np.cross(y0, approach)
    recovered = math.atan2(palm_x @ y0, palm_x @ x0)
    assert _angle_difference(recovered, x[3]) < 1e-9


def test_zero_roll_reference_for_a_sideways_approach():
    space = PoseSpace([-0.05] * 3, [0.05] * 3, [0, 0, 0], finger_length=0.1)
    palm_x, palm_y, palm_z = _axes(space.decode([-0.12, 0.0, 0.0, 0.0]).orientation)
    np.testing.assert_allclose(palm_z, EX, atol=1e-12)  # approaching along +x
    np.testing.assert_allclose(palm_y, EY, atol=1e-12)  # horizontal
    np.testing.assert_allclose(palm_x, -EZ, atol=1e-12)  # pointing down
    _, palm_y_quarter, _ = _axes(space.decode([-0.12, 0.0, 0.0, math.pi / 2]).orientation)
    np.testing.assert_allclose(palm_y_quarter, EZ, atol=1e-12)  # +x turned toward +y


@pytest.mark.parametrize(
    ("offset", "expected_z", "expected_x"),
    [
        ((0.0, 0.0, 0.1), -EZ, -EX),  # directly above
        ((0.0, 0.0, -0.1), EZ, EX),  # directly below
        ((0.0, 0.0, 0.0), -EZ, -EX),  # exactly at the centre: treated as from above
    ],
)
def test_degenerate_positions_decode_deterministically(offset, expected_z, expected_x):
    center = np.array([0.01, -0.02, 0.05])
    space = PoseSpace(center - 0.04, center + 0.04, center, finger_length=0.1)
    point = [*(center + offset), 0.0]
    first, second = space.decode(point), space.decode(point)
    np.testing.assert_array_equal(first.orientation, second.orientation)
    palm_x, palm_y, palm_z = _axes(first.orientation)
    np.testing.assert_allclose(palm_z, expected_z, atol=1e-12)
    np.testing.assert_allclose(palm_x, expected_x, atol=1e-12)
    np.testing.assert_allclose(palm_y, EY, atol=1e-12)


def test_from_above_is_the_limit_of_the_yaw_zero_side():
    center = np.zeros(3)
    space = PoseSpace([-0.05] * 3, [0.05] * 3, center, finger_length=0.1)
    above = space.decode([0.0, 0.0, 0.1, 0.7]).orientation
    beside = space.decode([-1e-9, 0.0, 0.1, 0.7]).orientation  # yaw 0 side of the vertical
    np.testing.assert_allclose(_axes(above), _axes(beside), atol=1e-7)


def test_roll_pi_and_minus_pi_are_one_pose():
    space = PoseSpace([-0.05] * 3, [0.05] * 3, [0, 0, 0], finger_length=0.1)
    a = space.decode([0.08, 0.03, 0.02, math.pi]).orientation
    b = space.decode([0.08, 0.03, 0.02, -math.pi]).orientation
    np.testing.assert_allclose(_axes(a), _axes(b), atol=1e-12)


def test_vectorised_orientation_matches_single_points():
    rng = np.random.default_rng(3)
    positions = rng.uniform(-0.2, 0.2, size=(50, 3))
    rolls = rng.uniform(-math.pi, math.pi, size=50)
    center = np.array([0.01, 0.02, -0.03])
    batch = aim_orientation(positions, center, rolls)
    pairs = zip(positions, rolls, strict=True)
    single = np.array([aim_orientation(p, center, r) for p, r in pairs])
    np.testing.assert_allclose(batch, single, atol=1e-15)


@pytest.mark.parametrize("stiffness_range", [None, (0.1, 1.0)])
def test_decode_many_gives_each_point_its_decode(stiffness_range):
    space = PoseSpace([0, 0, 0], [0.1, 0.08, 0.2], [0.05, 0.03, 0.1], finger_length=0.09,
                      stiffness_range=stiffness_range)
    u = np.random.default_rng(11).random((40, space.space.dim))
    points = space.space.lower + u * (space.space.upper - space.space.lower)
    many = space.decode_many(points)
    assert len(many) == len(points)
    for point, pose in zip(points, many, strict=True):
        alone = space.decode(point)
        np.testing.assert_array_equal(pose.position, alone.position)
        np.testing.assert_allclose(pose.orientation, alone.orientation, rtol=0, atol=1e-15)
        assert pose.params == alone.params and pose.stiffness == alone.stiffness
    assert space.decode_many(np.empty((0, space.space.dim))) == []
    with pytest.raises(ValueError, match="stack"):
        space.decode_many(points[0])


def test_stiffness_is_the_fifth_parameter():
    space = PoseSpace(
        [0, 0, 0], [0.1, 0.1, 0.2], [0.05, 0.05, 0.1], finger_length=0.095, stiffness_range=(0.1, 1)
    )
    assert space.kind == "pose+stiffness"
    assert space.space.names == ("x", "y", "z", "roll", "stiffness")
    assert (space.space.lower[4], space.space.upper[4]) == (0.1, 1.0)
    pose = space.decode([0.0, 0.19, 0.0, 0.5, 0.35])
    assert pose.stiffness == 0.35 and pose.params["stiffness"] == 0.35
    four = PoseSpace([0, 0, 0], [0.1, 0.1, 0.2], [0.05, 0.05, 0.1], finger_length=0.095)
    assert four.kind == "pose" and four.space.dim == 4
    np.testing.assert_allclose(four.decode([0.0, 0.19, 0.0, 0.5]).orientation, pose.orientation)


def test_description_round_trip_decodes_the_same():
    space = PoseSpace(
        [0, 0, 0], [0.1, 0.1, 0.2], [0.05, 0.04, 0.1], finger_length=0.09, stiffness_range=(0.2, 1)
    )
    again = PoseSpace.from_dict(space.to_dict())
    x = [0.03, -0.05, 0.25, -2.0, 0.5]
    np.testing.assert_array_equal(again.decode(x).orientation, space.decode(x).orientation)
    assert again.space == space.space


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"center": [1.0, 0.0, 0.0]}, "outside the search box"),
        ({"finger_length": 0.0}, "finger_length"),
        ({"finger_length": float("nan")}, "finger_length"),
        ({"bounds_lower": [0.2, 0.0, 0.0]}, "exceeds"),
        ({"bounds_upper": [0.1, np.inf, 0.1]}, "finite"),
        ({"stiffness_range": (1.0, 0.5)}, "stiffness_range"),
        ({"stiffness_range": (0.0, 0.5)}, "stiffness_range"),
        ({"stiffness_range": (0.1, 0.5, 0.9)}, "stiffness_range"),
    ],
)
def test_invalid_spaces_are_refused(arguments, message):
    base = {
        "bounds_lower": [0.0, 0.0, 0.0],
        "bounds_upper": [0.1, 0.1, 0.1],
        "center": [0.05, 0.05, 0.05],
        "finger_length": 0.1,
    }
    base.update(arguments)
    lower, upper, center = base.pop("bounds_lower"), base.pop("bounds_upper"), base.pop("center")
    with pytest.raises(ValueError, match=message):
        PoseSpace(lower, upper, center, **base)


@pytest.mark.parametrize(
    ("x", "message"),
    [
        ([0.0, 0.0, 0.0], "shape"),
        ([0.5, 0.0, 0.0, 0.0], "outside the space"),
        ([0.0, 0.0, 0.0, 4.0], "outside the space"),
        ([[0.0, 0.0, 0.0, 0.0]], "one point"),
        ([0.0, float("nan"), 0.0, 0.0], "finite"),
    ],
)
def test_invalid_points_are_refused(x, message):
    space = PoseSpace([0.0] * 3, [0.1] * 3, [0.05] * 3, finger_length=0.1)
    with pytest.raises(ValueError, match=message):
        space.decode(x)


def test_floor_clips_the_search_box_but_never_above_the_aim_point():
    lower, upper, center = [-0.03, -0.03, 0.0], [0.03, 0.03, 0.1], [0.0, 0.0, 0.05]
    plain = PoseSpace(lower, upper, center, finger_length=0.095)
    clipped = PoseSpace(lower, upper, center, finger_length=0.095, floor=0.01)
    assert plain.space.lower[2] == pytest.approx(-0.095)
    assert clipped.space.lower[2] == pytest.approx(0.01)
    np.testing.assert_array_equal(clipped.space.upper, plain.space.upper)
    high = PoseSpace(lower, upper, center, finger_length=0.095, floor=0.2)
    assert high.space.lower[2] == pytest.approx(0.05)  # lowered to the aim point's height
    assert PoseSpace.from_dict(clipped.to_dict()).space.lower[2] == pytest.approx(0.01)
    with pytest.raises(ValueError, match="floor"):
        PoseSpace(lower, upper, center, finger_length=0.095, floor=float("nan"))
