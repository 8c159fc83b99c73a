"""Force closure and the wrench-space metrics on textbook grasps and independent computations."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from grasp_helpers import ring_contacts
from scipy.optimize import linprog

from graspbo.grasp import Contact, force_closure, grasp_metrics
from graspbo.grasp.gws import wrench_space
from graspbo.grasp.wrench import contact_arrays, primitive_wrenches

ORIGIN = np.zeros(3)


def test_cross_polytope_epsilon_and_volume_match_closed_form():
    # conv{+-e_i} in 6-D: facets x . s = 1 for sign vectors s, distance 1/sqrt(6); volume 2^6/6!
    points = np.vstack([np.eye(6), -np.eye(6)])
    space = wrench_space(points, margin=1e-6)
    assert space.force_closure
    assert space.epsilon == pytest.approx(1.0 / math.sqrt(6.0), rel=1e-8)
    assert space.volume == pytest.approx(64.0 / 720.0, rel=1e-8)


def test_shifted_hypercube_gives_no_closure_but_keeps_its_volume():
    corners = np.array(np.meshgrid(*[[0.0, 1.0]] * 6)).reshape(6, -1).T + 0.5
    space = wrench_space(corners, margin=1e-6)
    assert not space.force_closure and space.epsilon == 0.0
    assert space.volume == pytest.approx(1.0, rel=1e-8)
    assert "origin not strictly inside" in space.reason


def test_three_frictional_contacts_at_120_degrees_are_in_force_closure():
    metrics = grasp_metrics(ring_contacts(3), mu=0.5, center=ORIGIN, torque_scale=0.05)
    assert metrics.force_closure and metrics.reason is None
    assert metrics.eps > 0.0


def test_epsilon_of_the_120_degree_grasp_grows_with_friction():
    # a torque scale of ten radii keeps the normalized epsilon below its clip at 1
    values = [
        grasp_metrics(ring_contacts(3), mu=mu, center=ORIGIN, torque_scale=0.5).eps
        for mu in (0.1, 0.2, 0.3, 0.4, 0.5)
    ]
    assert all(0.0 < value < 1.0 for value in values)
    assert all(b > a for a, b in itertools.pairwise(values))


def test_antipodal_pair_cannot_resist_torque_about_its_axis():
    pair = [
        Contact(position=[0.05, 0, 0], normal=[-1, 0, 0]),
        Contact(position=[-0.05, 0, 0], normal=[1, 0, 0]),
    ]
    metrics = grasp_metrics(pair, mu=1.0, center=ORIGIN, torque_scale=0.05)
    assert not metrics.force_closure and metrics.eps == 0.0 and metrics.vol == 0.0
    assert "5 of the 6" in metrics.reason
    assert not force_closure(pair, mu=1.0, center=ORIGIN)


@pytest.mark.parametrize("count", [1, 3, 6])
def test_frictionless_contacts_need_at_least_seven(count):
    rng = np.random.default_rng(count)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    contacts = [Contact(position=0.05 * d, normal=-d) for d in directions]
    metrics = grasp_metrics(contacts, mu=0.0, center=ORIGIN, torque_scale=0.05)
    assert not metrics.force_closure and metrics.eps == 0.0
    assert f"{count} primitive wrenches" in metrics.reason


def test_frictionless_contacts_on_a_sphere_never_close():
    # every normal passes through the centre: no torque at all, whatever the count
    rng = np.random.default_rng(8)
    directions = rng.normal(size=(12, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    contacts = [Contact(position=0.05 * d, normal=-d) for d in directions]
    metrics = grasp_metrics(contacts, mu=0.0, center=ORIGIN, torque_scale=0.05)
    assert not metrics.force_closure and "3 of the 6" in metrics.reason


def test_frictionless_closure_agrees_with_a_linear_program_on_an_ellipsoid():
    rng = np.random.default_rng(9)
    semi_axes = np.array([0.03, 0.05, 0.08])
    outcomes = []
    for _ in range(12):
        count = int(rng.integers(7, 13))
        directions = rng.normal(size=(count, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        points = directions * semi_axes
        normals = -points / semi_axes**2  # inward gradient of the ellipsoid surface
        contacts = [Contact(position=p, normal=n) for p, n in zip(points, normals, strict=True)]
        expected = lp_force_closure(contacts, mu=0.0, edges=8, torque_scale=0.08)
        assert force_closure(contacts, mu=0.0, center=ORIGIN, torque_scale=0.08) == expected
        outcomes.append(expected)
    assert any(outcomes)


def test_contacts_all_on_one_side_of_a_box_give_none():
    rng = np.random.default_rng(7)
    contacts = [
        Contact(position=[x, y, 0.03], normal=[0, 0, -1])
        for x, y in rng.uniform(-0.04, 0.04, size=(6, 2))
    ]
    for mu in (0.3, 1.0, 3.0):
        metrics = grasp_metrics(contacts, mu=mu, center=ORIGIN, torque_scale=0.06)
        assert not metrics.force_closure and metrics.eps == 0.0
        assert metrics.reason


def test_no_contacts_and_coincident_contacts_are_reported_not_raised():
    empty = grasp_metrics([], mu=0.5, center=ORIGIN, torque_scale=0.1)
    assert (empty.iso, empty.eps, empty.vol, empty.uni) == (0.0, 0.0, 0.0, 0.0)
    assert empty.reason == "no contacts"
    same = [Contact(position=[0.1, 0, 0], normal=[-1, 0, 0])] * 4
    metrics = grasp_metrics(same, mu=0.5, center=ORIGIN, torque_scale=0.1)
    assert not metrics.force_closure and metrics.reason


def lp_force_closure(contacts, *, mu, edges, torque_scale=1.0):
    """Independent test: the origin is interior iff the wrenches span R^6 and some strictly
    positive combination of them vanishes (maximize the smallest coefficient by LP)."""
    positions, normals = contact_arrays(contacts)
    points = primitive_wrenches(
        positions, normals, mu=mu, edges=edges, center=ORIGIN, torque_scale=torque_scale
    )
    if np.linalg.matrix_rank(points, tol=1e-9) < 6:
        return False
    n = len(points)
    # variables: lambda (n) and t; maximize t s.t. W^T lambda = 0, sum lambda = 1, lambda >= t
    cost = np.r_[np.zeros(n), -1.0]
    equality = np.vstack([np.c_[points.T, np.zeros(6)], np.r_[np.ones(n), 0.0]])
    inequality = np.c_[-np.eye(n), np.ones(n)]
    result = linprog(
        cost,
        A_ub=inequality,
        b_ub=np.zeros(n),
        A_eq=equality,
        b_eq=np.r_[np.zeros(6), 1.0],
        bounds=[(0, None)] * n + [(None, None)],
    )
    return bool(result.status == 0 and -result.fun > 1e-9)


def test_force_closure_agrees_with_a_linear_program_on_random_grasps():
    rng = np.random.default_rng(11)
    agreements = {True: 0, False: 0}
    for _ in range(40):
        count = int(rng.integers(2, 6))
        directions = rng.normal(size=(count, 3))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        normals = -directions + rng.normal(scale=0.6, size=(count, 3))
        contacts = [Contact(position=0.05 * d, normal=n) for d, n in zip(directions, normals,
                                                                          strict=True)]
        expected = lp_force_closure(contacts, mu=0.5, edges=8, torque_scale=0.05)
        assert force_closure(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05) == expected
        agreements[expected] += 1
    assert agreements[True] >= 5 and agreements[False] >= 5


def test_epsilon_is_the_smallest_support_value_over_directions():
    rng = np.random.default_rng(12)
    contacts = ring_contacts(4, radius=0.05, height=0.01)
    positions, normals = contact_arrays(contacts)
    points = primitive_wrenches(
        positions, normals, mu=0.5, edges=8, center=ORIGIN, torque_scale=0.05
    )
    space = wrench_space(points, margin=1e-6)
    directions = rng.normal(size=(20000, 6))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    support = (directions @ points.T).max(axis=1)
    # the inscribed ball never pokes out, and random directions come close to touching it
    assert space.epsilon <= support.min() + 1e-12
    assert support.min() < 1.6 * space.epsilon
