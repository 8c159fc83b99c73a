"""Camera geometry of the grasp pictures: PyBullet's matrices, framing, table, view choice."""

from __future__ import annotations

import itertools

import numpy as np
import pybullet as p
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspbo.sim.camera import (
    TABLE_CLEARANCE,
    Camera,
    frame_subject,
    look_at,
    perspective,
    pick_views,
)


def _corners(lower, upper) -> np.ndarray:
    return np.array(list(itertools.product(*zip(lower, upper, strict=True))))


def test_matrices_are_those_pybullet_computes() -> None:
    eye, target = [0.7, -0.4, 0.5], [0.02, 0.01, 0.1]
    expected_view = np.array(p.computeViewMatrix(eye, target, [0, 0, 1])).reshape(4, 4).T
    np.testing.assert_allclose(look_at(eye, target), expected_view, atol=1e-6)
    expected_projection = np.array(p.computeProjectionMatrixFOV(50.0, 4 / 3, 0.01, 5.0))
    np.testing.assert_allclose(perspective(50.0, 4 / 3, 0.01, 5.0),
                               expected_projection.reshape(4, 4).T, rtol=1e-6)
    camera = Camera(eye=np.array(eye), target=np.array(target), aspect=4 / 3, far=5.0)
    view, projection = camera.gl_matrices()
    np.testing.assert_allclose(view, np.ravel(p.computeViewMatrix(eye, target, [0, 0, 1])),
                               atol=1e-6)
    assert len(projection) == 16


def test_pixels_put_the_target_at_the_centre_and_up_at_the_top() -> None:
    camera = Camera(eye=np.array([1.0, 0.0, 0.0]), target=np.zeros(3), aspect=2.0, far=5.0)
    pixels = camera.pixels([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.0, 0.1, 0.0],
                            [2.0, 0.0, 0.0]], 200, 100)
    np.testing.assert_allclose(pixels[0], [100.0, 50.0])
    assert pixels[1][1] < 50.0  # world up is up in the image (rows count from the top)
    assert pixels[2][0] > 100.0  # looking along -x, world +y is on the right
    assert np.all(np.isnan(pixels[3]))  # behind the eye


def test_a_one_metre_object_is_seen_whole_from_outside_its_bounding_sphere() -> None:
    lower, upper = np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 1.0])
    centre, radius = (lower + upper) / 2, np.linalg.norm(upper - lower) / 2
    for camera in frame_subject(lower, upper, aspect=4 / 3, table_height=0.0):
        assert np.linalg.norm(camera.eye - centre) > radius
        pixels = camera.pixels(_corners(lower, upper), 400, 300)
        assert np.all((pixels >= 0) & (pixels <= [400, 300]))


_box = st.tuples(
    st.floats(-1.0, 1.0), st.floats(-1.0, 1.0),  # centre x, y
    st.floats(0.0, 0.5),  # bottom above the table top
    st.floats(0.03, 2.0), st.floats(0.03, 2.0), st.floats(0.03, 2.0),  # sizes
)


@settings(max_examples=200, deadline=None)
@given(_box, st.floats(-0.5, 1.0), st.floats(0.5, 3.0))
def test_every_camera_stands_above_the_table_and_sees_the_whole_box(box, table, aspect) -> None:
    x, y, bottom, sx, sy, sz = box
    lower = np.array([x - sx / 2, y - sy / 2, table + bottom])
    upper = lower + np.array([sx, sy, sz])
    cameras = frame_subject(lower, upper, aspect=aspect, table_height=table)
    assert len(cameras) == 8
    for camera in cameras:
        assert camera.eye[2] >= table + TABLE_CLEARANCE - 1e-9
        pixels = camera.pixels(_corners(lower, upper), 100, 100)
        assert np.all(np.isfinite(pixels))
        assert np.all((pixels >= 0) & (pixels <= 100))


def test_a_low_flat_subject_lifts_the_cameras_above_the_table() -> None:
    lower, upper = np.array([-0.02, -0.02, 0.0]), np.array([0.02, 0.02, 0.004])
    for camera in frame_subject(lower, upper, aspect=1.0, table_height=0.0):
        assert camera.eye[2] >= TABLE_CLEARANCE - 1e-9


def _ring() -> list[Camera]:
    return frame_subject([-0.1, -0.1, 0.0], [0.1, 0.1, 0.2], aspect=4 / 3, table_height=0.0)


def test_the_view_that_sees_most_comes_first_and_the_second_stands_apart() -> None:
    cameras = _ring()
    seen = [3, 5, 2, 1, 0, 4, 1, 0]
    first, second = pick_views(cameras, seen, approach=[0.0, 0.0, -1.0])
    assert first is cameras[1]
    assert second is cameras[5]  # index 6 and 7 see less; 5 is 180 degrees from 1


def test_among_equal_views_those_across_the_approach_come_first() -> None:
    cameras = _ring()
    # A side grasp along world +x: views from +-x look along the approach axis.
    first, second = pick_views(cameras, [2] * 8, approach=[1.0, 0.0, 0.0])
    for camera in (first, second):
        assert abs(camera.direction()[0]) < 1e-9
    assert first.eye[1] * second.eye[1] < 0.0


def test_pick_views_needs_one_count_per_camera() -> None:
    with pytest.raises(ValueError, match="one count per camera"):
        pick_views(_ring(), [1, 2], approach=[0.0, 0.0, -1.0])
