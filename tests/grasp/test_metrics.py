"""Q_iso and Q_uni closed forms, and the properties every metric must have."""

from __future__ import annotations

import math

import numpy as np
import pytest
from grasp_helpers import ring_contacts, rotation_matrix
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspbo.grasp import Contact, GraspMetrics, force_closure, grasp_metrics

ORIGIN = np.zeros(3)
METRIC_FIELDS = ("iso", "eps", "vol", "uni")


@pytest.mark.parametrize("scale_ratio", [1.0, 2.0, 0.5])
def test_isotropy_of_the_symmetric_three_contact_grasp_matches_hand_derivation(scale_ratio):
    # Three contacts at 120 degrees on a circle of radius R in the xy-plane, torque scale rho.
    # G G^T = sum_i G_i G_i^T = [[3 I, -S(sum r_i)/rho], [S(sum r_i)/rho, sum(R^2 I - r r^T)/rho^2]]
    # with sum r_i = 0 and sum r r^T = 1.5 R^2 diag(1, 1, 0): eigenvalues
    # 3, 3, 3 (force) and 1.5 k, 1.5 k, 3 k (torque) with k = (R / rho)^2.
    radius = 0.05
    rho = scale_ratio * radius
    k = (radius / rho) ** 2
    eigenvalues = np.array([3, 3, 3, 1.5 * k, 1.5 * k, 3 * k])
    expected = math.sqrt(eigenvalues.min() / eigenvalues.max())
    metrics = grasp_metrics(ring_contacts(3, radius), mu=0.5, center=ORIGIN, torque_scale=rho)
    assert metrics.iso == pytest.approx(expected, rel=1e-10)
    if scale_ratio == 1.0:
        assert metrics.iso == pytest.approx(1.0 / math.sqrt(2.0), rel=1e-10)


def test_isotropy_is_zero_below_three_contacts():
    pair = ring_contacts(2)
    assert grasp_metrics(pair, mu=0.5, center=ORIGIN, torque_scale=0.05).iso == 0.0


def _planar_two_link_jacobian(l1: float, l2: float, q1: float, q2: float) -> np.ndarray:
    """Tip position Jacobian of a planar 2R finger moving in the xy-plane (3 x 2)."""
    s1, c1 = math.sin(q1), math.cos(q1)
    s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12], [0, 0]])


def test_uniformity_of_a_two_link_finger_matches_hand_derivation():
    # l1 = l2 = 1, q = (0, pi/2): J = [[-1, -1], [1, 0], [0, 0]], J^T J = [[2, 1], [1, 1]] with
    # eigenvalues (3 +- sqrt 5) / 2, so sigma_min / sigma_max = sqrt((3 - sqrt5) / (3 + sqrt5)).
    jacobian = _planar_two_link_jacobian(1.0, 1.0, 0.0, math.pi / 2)
    contact = [Contact(position=[0, 1, 0], normal=[0, -1, 0])]
    metrics = grasp_metrics(
        contact, mu=0.5, center=ORIGIN, torque_scale=1.0, hand_jacobian=jacobian
    )
    expected = math.sqrt((3 - math.sqrt(5)) / (3 + math.sqrt(5)))
    assert metrics.uni == pytest.approx(expected, rel=1e-10)


def test_uniformity_ignores_joints_that_move_no_contact():
    rng = np.random.default_rng(3)
    jacobian = rng.normal(size=(9, 6))
    padded = np.hstack([jacobian[:, :2], np.zeros((9, 2)), jacobian[:, 2:]])
    contacts = ring_contacts(3)
    plain = grasp_metrics(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05,
                          hand_jacobian=jacobian)
    with_idle = grasp_metrics(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05,
                              hand_jacobian=padded)
    assert with_idle.uni == pytest.approx(plain.uni, rel=1e-12)
    assert 0.0 < plain.uni < 1.0


def test_uniformity_is_zero_without_jacobian_and_at_a_singularity():
    contacts = ring_contacts(3)
    assert grasp_metrics(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05).uni == 0.0
    stretched = _planar_two_link_jacobian(0.05, 0.04, 0.3, 0.0)  # straight finger: singular
    one = [Contact(position=[0.09, 0, 0], normal=[-1, 0, 0])]
    assert grasp_metrics(one, mu=0.5, center=ORIGIN, torque_scale=0.1,
                         hand_jacobian=stretched).uni == 0.0


def test_as_dict_lists_every_field():
    metrics = grasp_metrics(ring_contacts(3), mu=0.5, center=ORIGIN, torque_scale=0.05)
    assert metrics.as_dict() == {
        "iso": metrics.iso, "eps": metrics.eps, "vol": metrics.vol, "uni": metrics.uni,
        "force_closure": True, "reason": None, "raw_iso": metrics.raw_iso,
        "raw_eps": metrics.raw_eps, "raw_vol": metrics.raw_vol, "raw_uni": metrics.raw_uni,
        "sup": metrics.sup, "raw_sup": metrics.raw_sup,
        "res": metrics.res, "raw_res": metrics.raw_res,
    }


# ----------------------------------------------------------------------------- properties

unit = st.floats(-1.0, 1.0, allow_nan=False)


@st.composite
def grasps(draw, min_contacts=1, max_contacts=6):
    """Random grasps: contacts within 0.1 m of a centre, and a (3k, n) hand Jacobian."""
    count = draw(st.integers(min_contacts, max_contacts))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    center = rng.normal(scale=0.05, size=3)
    positions = center + rng.uniform(-0.1, 0.1, size=(count, 3))
    # mostly inward-facing normals, so that force closure occurs in a fair share of draws
    normals = -(positions - center) + rng.normal(scale=0.08, size=(count, 3))
    contacts = [Contact(position=p, normal=n) for p, n in zip(positions, normals, strict=True)]
    jacobian = rng.normal(scale=0.05, size=(3 * count, draw(st.integers(1, 8))))
    mu = draw(st.sampled_from([0.0, 0.3, 0.5, 1.0]))
    torque_scale = draw(st.floats(0.05, 0.3))
    return contacts, center, jacobian, mu, torque_scale


def _score(contacts, center, jacobian, mu, scale) -> GraspMetrics:
    return grasp_metrics(contacts, mu=mu, center=center, torque_scale=scale,
                         hand_jacobian=jacobian)


def _assert_same(a: GraspMetrics, b: GraspMetrics) -> None:
    assert a.force_closure == b.force_closure
    for name in METRIC_FIELDS:
        assert getattr(a, name) == pytest.approx(getattr(b, name), abs=1e-7), name


PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(grasps(), st.integers(0, 2**32 - 1))
def test_metrics_are_invariant_to_a_rigid_motion_of_the_whole_grasp(grasp, seed):
    contacts, center, jacobian, mu, scale = grasp
    rng = np.random.default_rng(seed)
    rotation = rotation_matrix(rng)
    shift = rng.uniform(-1.0, 1.0, size=3)
    moved = [
        Contact(position=rotation @ c.position + shift, normal=rotation @ c.normal)
        for c in contacts
    ]
    rows = np.kron(np.eye(len(contacts)), rotation)  # rotates each contact's three rows
    _assert_same(
        _score(contacts, center, jacobian, mu, scale),
        _score(moved, rotation @ center + shift, rows @ jacobian, mu, scale),
    )


@PROPERTY
@given(grasps(), st.integers(0, 2**32 - 1))
def test_permuting_contacts_changes_nothing(grasp, seed):
    contacts, center, jacobian, mu, scale = grasp
    order = np.random.default_rng(seed).permutation(len(contacts))
    rows = (3 * order[:, None] + np.arange(3)).reshape(-1)
    _assert_same(
        _score(contacts, center, jacobian, mu, scale),
        _score([contacts[i] for i in order], center, jacobian[rows], mu, scale),
    )


@PROPERTY
@given(grasps())
def test_metrics_lie_in_the_unit_interval_and_epsilon_is_positive_exactly_with_closure(grasp):
    contacts, center, jacobian, mu, scale = grasp
    metrics = _score(contacts, center, jacobian, mu, scale)
    for name in METRIC_FIELDS:
        assert 0.0 <= getattr(metrics, name) <= 1.0
    assert (metrics.eps > 0.0) == metrics.force_closure
    assert (metrics.reason is None) == metrics.force_closure
    assert force_closure(contacts, mu=mu, center=center, torque_scale=scale) == (
        metrics.force_closure
    )


finite = st.floats(allow_nan=False, allow_infinity=False)
nonzero_vectors = st.lists(finite, min_size=3, max_size=3).filter(
    lambda v: max(abs(x) for x in v) >= 1e-12
)


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.tuples(st.lists(finite, min_size=3, max_size=3), nonzero_vectors), max_size=5),
    st.lists(finite, min_size=3, max_size=3),
    st.floats(1e-300, 1e300),
    st.sampled_from([0.0, 0.5, 2.0]),
)
def test_metrics_are_finite_for_any_finite_input(pairs, center, scale, mu):
    contacts = [Contact(position=p, normal=n) for p, n in pairs]
    jacobian = np.ones((3 * len(contacts), 2))
    metrics = grasp_metrics(contacts, mu=mu, center=center, torque_scale=scale,
                            hand_jacobian=jacobian)
    for name in METRIC_FIELDS:
        value = getattr(metrics, name)
        assert math.isfinite(value) and 0.0 <= value <= 1.0
    assert (metrics.eps > 0.0) == metrics.force_closure


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"position": [np.nan, 0, 0], "normal": [1, 0, 0]}, "position"),
        ({"position": [0, 0, 0], "normal": [0, 0, 0]}, "normal"),
        ({"position": [0, 0, 0], "normal": [1, 0, np.inf]}, "normal"),
        ({"position": [0, 0, 0], "normal": [1, 0, 0], "force": -1.0}, "force"),
        ({"position": [0, 0], "normal": [1, 0, 0]}, "position"),
    ],
)
def test_bad_contacts_raise_value_errors_naming_the_problem(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Contact(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mu": -0.1}, "mu"),
        ({"mu": float("nan")}, "mu"),
        ({"edges": 2}, "edges"),
        ({"edges": 8.0}, "edges"),
        ({"center": [0, 0]}, "center"),
        ({"center": [0, np.nan, 0]}, "center"),
        ({"torque_scale": 0.0}, "torque_scale"),
        ({"torque_scale": float("inf")}, "torque_scale"),
        ({"hand_jacobian": np.zeros((6, 4))}, "hand_jacobian"),
        ({"hand_jacobian": np.full((9, 4), np.nan)}, "hand_jacobian"),
        ({"margin": -1.0}, "margin"),
    ],
)
def test_bad_parameters_raise_value_errors_naming_the_problem(kwargs, message):
    arguments = {"mu": 0.5, "center": ORIGIN, "torque_scale": 0.05} | kwargs
    with pytest.raises(ValueError, match=message):
        grasp_metrics(ring_contacts(3), **arguments)


def test_non_contacts_are_rejected():
    with pytest.raises(TypeError, match="Contact"):
        force_closure([(0, 0, 0)], mu=0.5, center=ORIGIN)
