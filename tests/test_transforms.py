"""graspbo.transforms: round trips, orthonormality, and agreement with PyBullet's own math."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from hypothesis import given, settings
from hypothesis import strategies as st

from graspbo.transforms import (
    apply_transform,
    axis_angle,
    axis_angle_quaternion,
    canonical_quaternion,
    invert_transform,
    matrix_to_quaternion,
    pose_transform,
    quaternion_conjugate,
    quaternion_multiply,
    quaternion_rotate,
    quaternion_to_matrix,
    rotation_angle,
    rpy_matrix,
    transform,
    wrap_angle,
    yaw_matrix,
)

ANGLE = st.floats(-math.pi, math.pi, allow_nan=False)
COMPONENT = st.floats(-1.0, 1.0, allow_nan=False)
QUATERNION = st.tuples(COMPONENT, COMPONENT, COMPONENT, COMPONENT).filter(
    lambda q: np.linalg.norm(q) > 0.1)
VECTOR = st.tuples(*[st.floats(-2.0, 2.0, allow_nan=False)] * 3)
AXIS = VECTOR.filter(lambda v: np.linalg.norm(v) > 0.1)


def _unit(q: tuple[float, ...]) -> np.ndarray:
    return np.asarray(q) / np.linalg.norm(q)


@given(QUATERNION)
def test_quaternion_to_matrix_is_a_rotation_and_agrees_with_pybullet(q: tuple[float, ...]) -> None:
    matrix = quaternion_to_matrix(q)
    np.testing.assert_allclose(matrix @ matrix.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(matrix) > 0.0
    bullet = np.array(p.getMatrixFromQuaternion(_unit(q).tolist())).reshape(3, 3)
    np.testing.assert_allclose(matrix, bullet, atol=1e-12)


@given(QUATERNION)
def test_matrix_to_quaternion_inverts_quaternion_to_matrix(q: tuple[float, ...]) -> None:
    back = matrix_to_quaternion(quaternion_to_matrix(q))
    assert back[3] >= 0.0
    # q and -q are one rotation; with w = 0 both signs are canonical.
    assert abs(float(back @ canonical_quaternion(q))) > 1.0 - 1e-12


@given(ANGLE, st.floats(-1.5, 1.5), ANGLE)
def test_rpy_matrix_agrees_with_pybullet_euler(roll: float, pitch: float, yaw: float) -> None:
    bullet = p.getQuaternionFromEuler([roll, pitch, yaw])
    np.testing.assert_allclose(rpy_matrix(roll, pitch, yaw), quaternion_to_matrix(bullet),
                               atol=1e-12)


@given(ANGLE)
def test_yaw_matrix_is_rpy_with_yaw_only(yaw: float) -> None:
    np.testing.assert_allclose(yaw_matrix(yaw), rpy_matrix(0.0, 0.0, yaw), atol=1e-15)


@given(AXIS, st.lists(ANGLE, min_size=1, max_size=5))
def test_axis_angle_matrix_and_quaternion_agree(axis_v: tuple[float, ...],
                                                angles: list[float]) -> None:
    axis = _unit(axis_v)
    matrices = axis_angle(axis, angles)
    assert matrices.shape == (len(angles), 3, 3)
    quaternions = axis_angle_quaternion(axis, np.array(angles))
    np.testing.assert_allclose(matrices, quaternion_to_matrix(quaternions), atol=1e-12)
    np.testing.assert_allclose(matrices @ axis, np.broadcast_to(axis, (len(angles), 3)),
                               atol=1e-12)
    np.testing.assert_allclose(rotation_angle(np.eye(3), matrices), np.abs(angles), atol=1e-6)


@given(QUATERNION, QUATERNION, VECTOR)
def test_quaternion_algebra_matches_matrices(a: tuple[float, ...], b: tuple[float, ...],
                                             v: tuple[float, ...]) -> None:
    qa, qb = _unit(a), _unit(b)
    np.testing.assert_allclose(quaternion_to_matrix(quaternion_multiply(qa, qb)),
                               quaternion_to_matrix(qa) @ quaternion_to_matrix(qb), atol=1e-12)
    np.testing.assert_allclose(quaternion_rotate(qa, v), quaternion_to_matrix(qa) @ v,
                               atol=1e-12)
    np.testing.assert_allclose(quaternion_to_matrix(quaternion_conjugate(qa)),
                               quaternion_to_matrix(qa).T, atol=1e-12)


@given(QUATERNION, VECTOR, VECTOR)
def test_transform_invert_and_apply_round_trip(q: tuple[float, ...], t: tuple[float, ...],
                                               point: tuple[float, ...]) -> None:
    matrix = pose_transform(t, q)
    np.testing.assert_array_equal(matrix, transform(quaternion_to_matrix(q), t))
    np.testing.assert_allclose(invert_transform(matrix) @ matrix, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(invert_transform(matrix), np.linalg.inv(matrix), atol=1e-12)
    moved = apply_transform(matrix, point)
    np.testing.assert_allclose(apply_transform(invert_transform(matrix), moved), point,
                               atol=1e-12)
    # PyBullet's multiplyTransforms computes in single precision.
    position, _ = p.multiplyTransforms(list(t), _unit(q).tolist(), list(point), [0, 0, 0, 1])
    np.testing.assert_allclose(moved, position, atol=1e-5)


def test_one_rotation_converts_bit_for_bit_as_in_a_stack() -> None:
    # A single quaternion or matrix takes a scalar path; it must give exactly the stacked result,
    # for every pivot of the matrix conversion (each axis flip by pi and the identity among them).
    rng = np.random.default_rng(7)
    quaternions = rng.normal(size=(400, 4)) * rng.choice([1e-3, 1.0, 30.0], size=(400, 1))
    quaternions[::5, 3] = 0.0
    pivots = [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]),
              np.diag([-1.0, -1.0, 1.0])]
    matrices = np.concatenate([quaternion_to_matrix(quaternions), pivots])
    stacked_matrices = quaternion_to_matrix(quaternions)
    for quaternion, stacked in zip(quaternions, stacked_matrices, strict=True):
        np.testing.assert_array_equal(quaternion_to_matrix(quaternion), stacked)
    stacked_quaternions = matrix_to_quaternion(matrices)
    for matrix, stacked in zip(matrices, stacked_quaternions, strict=True):
        one = matrix_to_quaternion(matrix)
        np.testing.assert_array_equal(one, stacked)
        np.testing.assert_array_equal(np.signbit(one), np.signbit(stacked))


def test_transforms_broadcast_over_leading_axes() -> None:
    rng = np.random.default_rng(0)
    q = rng.normal(size=(5, 2, 4))
    assert quaternion_to_matrix(q).shape == (5, 2, 3, 3)
    assert matrix_to_quaternion(quaternion_to_matrix(q)).shape == (5, 2, 4)
    frames = np.broadcast_to(np.eye(4), (5, 2, 4, 4)).copy()
    frames[..., :3, :3] = quaternion_to_matrix(q)
    assert invert_transform(frames).shape == (5, 2, 4, 4)
    assert apply_transform(frames[0, 0], rng.normal(size=(7, 3))).shape == (7, 3)


@settings(max_examples=200)
@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_lands_in_a_half_open_turn(angle: float) -> None:
    wrapped = float(wrap_angle(angle))
    assert -math.pi <= wrapped < math.pi
    assert math.isclose(math.cos(wrapped), math.cos(angle), abs_tol=1e-9)
    assert math.isclose(math.sin(wrapped), math.sin(angle), abs_tol=1e-9)


def test_wrap_angle_of_arrays_and_boundaries() -> None:
    np.testing.assert_array_equal(wrap_angle([math.pi, -math.pi, 0.0, 3 * math.pi]),
                                  [-math.pi, -math.pi, 0.0, -math.pi])
