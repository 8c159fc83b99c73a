"""The gravity support: an independent linear program, closed-form bounds, its symmetry."""

from __future__ import annotations

import numpy as np
import pytest
from grasp_helpers import ring_contacts
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy import optimize

from graspbo.grasp import Contact, grasp_metrics
from graspbo.grasp.tolerances import DEFAULT_CONE_EDGES
from graspbo.grasp.wrench import contact_arrays, primitive_wrenches

ORIGIN = np.zeros(3)
SCALE = 0.05


def _support_by_linear_program(contacts: list[Contact], center: np.ndarray, mu: float,
                               scale: float) -> float:
    """max t such that t e_z (an upward force, no torque) is a convex combination of the
    primitive wrenches: the L1 wrench space's reach along it, without a hull."""
    positions, normals = contact_arrays(contacts)
    wrenches = primitive_wrenches(positions, normals, mu=mu, edges=DEFAULT_CONE_EDGES,
                                  center=center, torque_scale=scale)
    k = len(wrenches)
    direction = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    # variables (lambda_1..lambda_k, t): W^T lambda - t d = 0, sum lambda = 1
    equality = np.vstack([np.hstack([wrenches.T, -direction[:, None]]),
                          np.append(np.ones(k), 0.0)])
    result = optimize.linprog(np.append(np.zeros(k), -1.0), A_eq=equality,
                              b_eq=np.append(np.zeros(6), 1.0),
                              bounds=[(0.0, None)] * k + [(None, None)], method="highs")
    assert result.status == 0
    return float(result.x[-1])


def _support(contacts: list[Contact], center: np.ndarray = ORIGIN, mu: float = 0.5) -> float:
    metrics = grasp_metrics(contacts, mu=mu, center=center, torque_scale=SCALE)
    assert metrics.force_closure
    return metrics.raw_sup


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0])
def test_a_side_grasp_holds_by_friction_alone(mu: float) -> None:
    # Horizontal normals: every cone edge rises by at most mu per unit normal force, and the
    # ring's symmetric upward edges cancel in force and torque.
    support = _support(ring_contacts(3, radius=SCALE), mu=mu)
    assert mu * np.cos(np.pi / DEFAULT_CONE_EDGES) - 1e-9 <= support <= mu + 1e-9


def test_a_contact_under_the_centre_holds_more_than_friction() -> None:
    below = Contact(position=[0.0, 0.0, -SCALE], normal=[0.0, 0.0, 1.0])
    above = Contact(position=[0.0, 0.0, SCALE], normal=[0.0, 0.0, -1.0])
    ring = ring_contacts(3, radius=SCALE)
    cradled, pinned = _support([*ring, below]), _support([*ring, above])
    assert cradled >= 1.0 - 1e-9  # the lower contact's normal alone lifts, through the centre
    assert cradled <= np.sqrt(1.0 + 0.5**2) + 1e-9  # no edge rises by more than its length
    assert pinned < 0.5 + 1e-9 < cradled  # pushing down adds nothing to friction's lift


def test_no_support_without_force_closure() -> None:
    metrics = grasp_metrics(ring_contacts(2, radius=SCALE), mu=0.0, center=ORIGIN,
                            torque_scale=SCALE)
    assert not metrics.force_closure and metrics.raw_sup == 0.0 and metrics.sup == 0.0


@st.composite
def closing_grasps(draw):
    """Random force-closure grasps: 3-6 contacts around a centre, mostly inward normals."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    for _ in range(100):
        count = int(rng.integers(3, 7))
        center = rng.normal(scale=0.02, size=3)
        positions = center + rng.uniform(-0.06, 0.06, size=(count, 3))
        normals = -(positions - center) + rng.normal(scale=0.03, size=(count, 3))
        contacts = [Contact(position=p, normal=n) for p, n in zip(positions, normals,
                                                                   strict=True)]
        metrics = grasp_metrics(contacts, mu=0.5, center=center, torque_scale=SCALE)
        if metrics.force_closure and metrics.raw_eps > 1e-3:
            return contacts, center
    raise AssertionError("no force-closure grasp drawn")


PROPERTY = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(closing_grasps())
def test_support_is_the_linear_programs_optimum(grasp) -> None:
    contacts, center = grasp
    expected = _support_by_linear_program(contacts, center, 0.5, SCALE)
    assert _support(contacts, center) == pytest.approx(expected, rel=1e-6, abs=1e-9)


@PROPERTY
@given(closing_grasps(), st.floats(-np.pi, np.pi), st.floats(-0.5, 0.5))
def test_turning_the_grasp_about_the_vertical_changes_no_support(grasp, angle, shift) -> None:
    contacts, center = grasp
    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    offset = np.array([shift, -shift, 2.0 * shift])
    moved = [Contact(position=turn @ x.position + offset, normal=turn @ x.normal)
             for x in contacts]
    assert _support(moved, turn @ center + offset) == pytest.approx(_support(contacts, center),
                                                                    rel=1e-6, abs=1e-9)


@PROPERTY
@given(closing_grasps())
def test_support_is_at_least_epsilon(grasp) -> None:
    # epsilon is the hull's nearest facet over every direction, the support one direction's
    contacts, center = grasp
    metrics = grasp_metrics(contacts, mu=0.5, center=center, torque_scale=SCALE)
    assert metrics.raw_sup >= metrics.raw_eps - 1e-9
