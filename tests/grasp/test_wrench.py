"""Contact frames, friction cones, primitive wrenches and the grasp matrix."""

from __future__ import annotations

import numpy as np

from graspbo.grasp.wrench import cone_edges, contact_frames, grasp_matrix, primitive_wrenches, skew


def _random_grasp(rng: np.random.Generator, count: int) -> tuple[np.ndarray, ...]:
    positions = rng.normal(scale=0.05, size=(count, 3))
    normals = rng.normal(size=(count, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return positions, normals, rng.normal(scale=0.01, size=3)


def test_skew_matches_cross_product():
    rng = np.random.default_rng(0)
    v, x = rng.normal(size=(2, 5, 3))
    np.testing.assert_allclose(skew(v) @ x[..., None], np.cross(v, x)[..., None], atol=1e-12)


def test_frames_are_right_handed_orthonormal_with_normal_last():
    positions, normals, center = _random_grasp(np.random.default_rng(1), 7)
    frames = contact_frames(positions, normals, center)
    for frame, normal in zip(frames, normals, strict=True):
        np.testing.assert_allclose(frame.T @ frame, np.eye(3), atol=1e-12)
        assert np.linalg.det(frame) > 0.999
        np.testing.assert_allclose(frame[:, 2], normal, atol=1e-12)


def test_cone_edges_have_unit_normal_component_and_friction_angle():
    positions, normals, center = _random_grasp(np.random.default_rng(2), 4)
    frames = contact_frames(positions, normals, center)
    mu = 0.7
    edges = cone_edges(frames, mu, 8)
    assert edges.shape == (4, 8, 3)
    normal_part = np.einsum("kmi,ki->km", edges, normals)
    np.testing.assert_allclose(normal_part, 1.0, atol=1e-12)
    tangential = edges - normal_part[..., None] * normals[:, None, :]
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=-1), mu, atol=1e-12)
    # the eight edges are evenly spread: consecutive tangential parts 45 degrees apart
    cosines = np.einsum("kmi,kmi->km", tangential, np.roll(tangential, 1, axis=1)) / mu**2
    np.testing.assert_allclose(cosines, np.cos(np.pi / 4), atol=1e-12)


def test_frictionless_cone_is_the_normal():
    positions, normals, center = _random_grasp(np.random.default_rng(3), 3)
    edges = cone_edges(contact_frames(positions, normals, center), 0.0, 8)
    np.testing.assert_allclose(edges[:, 0], normals)
    assert edges.shape == (3, 1, 3)


def test_primitive_wrench_is_force_and_scaled_torque_about_center():
    positions, normals, center = _random_grasp(np.random.default_rng(4), 3)
    scale = 0.12
    wrenches = primitive_wrenches(
        positions, normals, mu=0.5, edges=8, center=center, torque_scale=scale
    ).reshape(3, 8, 6)
    forces = wrenches[..., :3]
    for i in range(3):
        for force, wrench in zip(forces[i], wrenches[i], strict=True):
            lever = positions[i] - center
            expected = np.array(
                [
                    lever[1] * force[2] - lever[2] * force[1],
                    lever[2] * force[0] - lever[0] * force[2],
                    lever[0] * force[1] - lever[1] * force[0],
                ]
            )
            np.testing.assert_allclose(wrench[3:], expected / scale, atol=1e-12)


def test_grasp_matrix_maps_contact_frame_forces_to_object_wrench():
    rng = np.random.default_rng(5)
    positions, normals, center = _random_grasp(rng, 4)
    scale = 0.08
    g = grasp_matrix(positions, normals, center=center, torque_scale=scale)
    assert g.shape == (6, 12)
    frames = contact_frames(positions, normals, center)
    local = rng.normal(size=(4, 3))
    world_forces = np.einsum("kij,kj->ki", frames, local)
    total_force = world_forces.sum(axis=0)
    total_torque = np.cross(positions - center, world_forces).sum(axis=0) / scale
    np.testing.assert_allclose(g @ local.reshape(-1), np.r_[total_force, total_torque], atol=1e-12)


def test_frame_follows_a_rigid_motion():
    rng = np.random.default_rng(6)
    positions, normals, center = _random_grasp(rng, 5)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    shift = rng.normal(size=3)
    frames = contact_frames(positions, normals, center)
    moved = contact_frames(positions @ q.T + shift, normals @ q.T, q @ center + shift)
    # the tangent is defined up to sign (even cones are symmetric under t -> -t)
    alignment = np.abs(np.einsum("ki,ki->k", moved[:, :, 0], frames[:, :, 0] @ q.T))
    np.testing.assert_allclose(alignment, 1.0, atol=1e-9)
