"""Soft-finger contacts (a patch that transmits a moment about its normal): the primitive
wrenches, force closure of a two-jaw pinch, and the metrics' invariances."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.grasp.contact import Contact
from graspbo.grasp.metrics import force_closure, grasp_metrics
from graspbo.grasp.wrench import patch_radii, primitive_wrenches

MU, EDGES = 0.5, 8
CENTER = np.zeros(3)


def _pinch(patch: float, half_width: float = 0.03) -> list[Contact]:
    """Two jaws pressing a box's opposite faces at x = -/+ half_width (normals into it)."""
    return [Contact(position=[-half_width, 0.0, 0.0], normal=[1.0, 0.0, 0.0],
                    patch_radius=patch),
            Contact(position=[half_width, 0.0, 0.0], normal=[-1.0, 0.0, 0.0],
                    patch_radius=patch)]


def test_point_contacts_keep_the_hard_finger_wrenches() -> None:
    contacts = _pinch(0.0)
    assert patch_radii(contacts) is None
    positions = np.array([c.position for c in contacts])
    normals = np.array([c.normal for c in contacts])
    hard = primitive_wrenches(positions, normals, mu=MU, edges=EDGES, center=CENTER,
                              torque_scale=0.05)
    zero = primitive_wrenches(positions, normals, mu=MU, edges=EDGES, center=CENTER,
                              torque_scale=0.05, patches=np.zeros(2))
    assert hard.shape == (2 * EDGES, 6) and np.array_equal(hard, zero)


def test_a_soft_contact_adds_plus_and_minus_mu_patch_about_its_normal() -> None:
    contacts = _pinch(0.004)
    positions = np.array([c.position for c in contacts])
    normals = np.array([c.normal for c in contacts])
    scale = 0.05
    hard = primitive_wrenches(positions, normals, mu=MU, edges=EDGES, center=CENTER,
                              torque_scale=scale).reshape(2, EDGES, 6)
    soft = primitive_wrenches(positions, normals, mu=MU, edges=EDGES, center=CENTER,
                              torque_scale=scale, patches=patch_radii(contacts))
    soft = soft.reshape(2, 2, EDGES, 6)  # contact, sign, edge
    for i, normal in enumerate(normals):
        for s, sign in enumerate((1.0, -1.0)):
            assert np.allclose(soft[i, s, :, :3], hard[i, :, :3])  # the same forces
            twist = soft[i, s, :, 3:] - hard[i, :, 3:]
            assert np.allclose(twist, sign * MU * 0.004 * normal / scale)


def test_a_two_jaw_pinch_is_in_force_closure_only_with_patches() -> None:
    # two point contacts cannot resist a turn about the line through them: rank 5 of 6
    assert not force_closure(_pinch(0.0), mu=MU, edges=EDGES, center=CENTER)
    assert force_closure(_pinch(0.004), mu=MU, edges=EDGES, center=CENTER)


def test_epsilon_grows_with_the_patch_and_is_rigid_motion_invariant() -> None:
    eps = [grasp_metrics(_pinch(a), mu=MU, edges=EDGES, center=CENTER,
                         torque_scale=0.05).raw_eps for a in (0.001, 0.003, 0.01)]
    assert 0.0 < eps[0] <= eps[1] <= eps[2]
    rng = np.random.default_rng(3)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = 0.7
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rotation = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    shift = np.array([0.3, -0.2, 0.5])
    moved = [Contact(position=rotation @ c.position + shift, normal=rotation @ c.normal,
                     patch_radius=c.patch_radius) for c in _pinch(0.003)]
    moved_eps = grasp_metrics(moved, mu=MU, edges=EDGES, center=shift,
                              torque_scale=0.05).raw_eps
    assert moved_eps == pytest.approx(eps[1], rel=1e-9, abs=1e-12)


def test_a_negative_patch_is_refused() -> None:
    with pytest.raises(ValueError, match="patch radius"):
        Contact(position=[0, 0, 0], normal=[0, 0, 1], patch_radius=-0.001)
