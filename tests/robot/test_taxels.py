"""The inverse taxel model: layout geometry, one contact per patch, and point Jacobians."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from graspbo.robot import TaxelLayout, patch_contact, point_jacobian, quaternion_matrix

quaternions = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1)
vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


@given(quaternions)
def test_quaternion_matrix_matches_scipy(q) -> None:
    expected = Rotation.from_quat(q).as_matrix()  # scipy's order is (x, y, z, w) too
    np.testing.assert_allclose(quaternion_matrix(q), expected, atol=1e-12)


def test_layout_centers_are_a_centred_grid_of_the_pitch_with_row_zero_at_the_tip() -> None:
    layout = TaxelLayout(rows=4, cols=3, pitch=0.005)
    centers = layout.centers()
    assert centers.shape == (4, 3, 3)
    np.testing.assert_allclose(centers.reshape(-1, 3).mean(axis=0), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.diff(centers[..., 0], axis=1), 0.005)  # along the columns
    np.testing.assert_allclose(np.diff(centers[..., 1], axis=0), -0.005)  # rows toward -y
    assert np.all(centers[..., 2] == 0.0)
    assert centers[0, 0, 1] == pytest.approx(1.5 * 0.005)


def test_one_active_taxel_puts_the_contact_on_its_centre() -> None:
    layout = TaxelLayout()
    taxels = np.zeros(layout.shape)
    taxels[1, 2] = [0.3, -0.2, 1.5]
    rotation = Rotation.from_euler("xyz", [0.3, -1.1, 2.0])
    position = np.array([0.1, -0.2, 0.3])
    contact = patch_contact(taxels, position, rotation.as_quat(), layout, finger=2)
    assert contact is not None
    expected = position + rotation.apply(layout.centers()[1, 2])
    np.testing.assert_allclose(contact.position, expected, atol=1e-15)
    # the normal opposes the measured force (shear included), in world coordinates
    force = rotation.apply([0.3, -0.2, 1.5])
    np.testing.assert_allclose(contact.normal, -force / np.linalg.norm(force), atol=1e-15)
    assert contact.force == pytest.approx(1.5)
    assert contact.finger == 2


def test_a_purely_normal_load_gives_the_patch_normal_and_shear_tilts_it_within_the_cone() -> None:
    layout = TaxelLayout()
    rotation = Rotation.from_euler("xyz", [0.3, -1.1, 2.0])
    pressed = np.zeros(layout.shape)
    pressed[1:3, 1:3, 2] = 1.0
    contact = patch_contact(pressed, np.zeros(3), rotation.as_quat(), layout)
    np.testing.assert_allclose(contact.normal, -rotation.as_matrix()[:, 2], atol=1e-15)
    mu = 0.5
    sheared = pressed.copy()
    sheared[1:3, 1:3, 0] = mu  # friction at the edge of the cone
    tilted = patch_contact(sheared, np.zeros(3), rotation.as_quat(), layout)
    angle = np.arccos(np.clip(tilted.normal @ contact.normal, -1.0, 1.0))
    assert angle == pytest.approx(np.arctan(mu))


def test_the_contact_is_the_normal_force_weighted_centroid() -> None:
    layout = TaxelLayout(pitch=0.01)
    taxels = np.zeros(layout.shape)
    taxels[0, 0, 2] = 1.0
    taxels[3, 3, 2] = 3.0
    contact = patch_contact(taxels, np.zeros(3), [0, 0, 0, 1], layout)
    # Corners (-1.5, 1.5) and (1.5, -1.5) pitches, weights 1 and 3.
    np.testing.assert_allclose(contact.position, [0.0075, -0.0075, 0.0], atol=1e-15)
    assert contact.force == pytest.approx(4.0)


def test_readings_below_the_threshold_or_pulling_are_not_contact() -> None:
    layout = TaxelLayout(threshold=0.05)
    taxels = np.zeros(layout.shape)
    taxels[0, 0, 2] = 0.049
    taxels[1, 1, 2] = -2.0
    taxels[2, 2, :2] = [1.0, 1.0]  # shear without pressure
    assert patch_contact(taxels, np.zeros(3), [0, 0, 0, 1], layout) is None
    taxels[3, 3, 2] = 0.05
    contact = patch_contact(taxels, np.zeros(3), [0, 0, 0, 1], layout)
    assert contact is not None and contact.force == pytest.approx(0.05)
    np.testing.assert_allclose(contact.position, layout.centers()[3, 3])


@settings(max_examples=50)
@given(quaternions, vectors, quaternions, vectors)
def test_contacts_move_rigidly_with_the_patch(q_patch, t_patch, q_motion, t_motion) -> None:
    layout = TaxelLayout()
    rng = np.random.default_rng(0)
    taxels = np.abs(rng.normal(0.0, 0.5, layout.shape))
    motion = Rotation.from_quat(q_motion)
    patch = Rotation.from_quat(q_patch)
    before = patch_contact(taxels, t_patch, patch.as_quat(), layout)
    moved_position = motion.apply(t_patch) + np.asarray(t_motion)
    after = patch_contact(taxels, moved_position, (motion * patch).as_quat(), layout)
    assert before is not None and after is not None
    np.testing.assert_allclose(after.position, motion.apply(before.position.copy()) + t_motion,
                               atol=1e-12)
    np.testing.assert_allclose(after.normal, motion.apply(before.normal.copy()), atol=1e-12)
    assert after.force == pytest.approx(before.force)


def test_bad_readings_are_refused() -> None:
    layout = TaxelLayout()
    with pytest.raises(ValueError, match="shape"):
        patch_contact(np.zeros((4, 4, 2)), np.zeros(3), [0, 0, 0, 1], layout)
    bad = np.zeros(layout.shape)
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        patch_contact(bad, np.zeros(3), [0, 0, 0, 1], layout)
    with pytest.raises(ValueError, match="quaternion"):
        quaternion_matrix([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="pitch"):
        TaxelLayout(pitch=0.0)
    with pytest.raises(ValueError, match="rows"):
        TaxelLayout(rows=0)


def _planar_finger(q: np.ndarray, lengths=(0.05, 0.045)) -> tuple[np.ndarray, np.ndarray]:
    """Tip frame of a two-link finger flexing about world -y: origin and rotation."""
    angle = q[0] + q[1]
    elbow = lengths[0] * np.array([np.sin(q[0]), 0.0, np.cos(q[0])])
    tip = elbow + lengths[1] * np.array([np.sin(angle), 0.0, np.cos(angle)])
    return tip, Rotation.from_rotvec([0.0, angle, 0.0]).as_matrix()


def test_point_jacobian_matches_finite_differences_of_the_kinematics() -> None:
    q = np.array([0.4, 0.7])
    lengths = (0.05, 0.045)
    tip, rotation = _planar_finger(q)
    # Geometric Jacobian of the tip frame: joints at the base and the elbow, axes world +y.
    axis = np.array([0.0, 1.0, 0.0])
    elbow = lengths[0] * np.array([np.sin(q[0]), 0.0, np.cos(q[0])])
    frame = np.zeros((6, 2))
    for column, joint in enumerate((np.zeros(3), elbow)):
        frame[:3, column] = np.cross(axis, tip - joint)
        frame[3:, column] = axis
    offset = np.array([0.004, 0.003, -0.006])  # a point fixed in the tip frame
    point = tip + rotation @ offset
    jacobian = point_jacobian(frame, tip, point)
    step = 1e-7
    numeric = np.zeros((3, 2))
    for column in range(2):
        dq = np.zeros(2)
        dq[column] = step
        plus_tip, plus_rot = _planar_finger(q + dq)
        minus_tip, minus_rot = _planar_finger(q - dq)
        numeric[:, column] = ((plus_tip + plus_rot @ offset)
                              - (minus_tip + minus_rot @ offset)) / (2 * step)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-8)
    with pytest.raises(ValueError, match="6, n_joints"):
        point_jacobian(frame[:3], tip, point)
