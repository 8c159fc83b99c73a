"""The transport resistance: a linear program on random contact sets, the closed form of an
antipodal pinch, its bounds by epsilon and the gravity support."""

from __future__ import annotations

import numpy as np
import pytest
from grasp_helpers import ring_contacts
from scipy import optimize

from graspbo.grasp import TRANSPORT_LOADS, Contact, grasp_metrics, transport_resistance
from graspbo.grasp.resistance import load_reaches
from graspbo.grasp.tolerances import DEFAULT_CONE_EDGES
from graspbo.grasp.wrench import contact_arrays, primitive_wrenches

SCALE = 0.05


def _wrenches(contacts: list[Contact], center: np.ndarray, mu: float) -> np.ndarray:
    positions, normals = contact_arrays(contacts)
    return primitive_wrenches(positions, normals, mu=mu, edges=DEFAULT_CONE_EDGES,
                              center=center, torque_scale=SCALE)


def _reach_by_linear_program(wrenches: np.ndarray, direction: np.ndarray) -> float:
    """max t such that t d is a convex combination of the primitive wrenches (no hull)."""
    k = len(wrenches)
    equality = np.vstack([np.hstack([wrenches.T, -direction[:, None]]),
                          np.append(np.ones(k), 0.0)])
    result = optimize.linprog(np.append(np.zeros(k), -1.0), A_eq=equality,
                              b_eq=np.append(np.zeros(6), 1.0),
                              bounds=[(0.0, None)] * k + [(None, None)], method="highs")
    assert result.status == 0
    return float(result.x[-1])


def _random_closing_grasps(count: int, seed: int) -> list[tuple[list[Contact], np.ndarray]]:
    """Force-closure grasps of 3-6 contacts with mostly inward normals around a centre."""
    rng = np.random.default_rng(seed)
    grasps = []
    while len(grasps) < count:
        k = int(rng.integers(3, 7))
        center = rng.normal(scale=0.02, size=3)
        positions = center + rng.uniform(-0.06, 0.06, size=(k, 3))
        normals = -(positions - center) + rng.normal(scale=0.03, size=(k, 3))
        contacts = [Contact(position=p, normal=n) for p, n in zip(positions, normals,
                                                                   strict=True)]
        if grasp_metrics(contacts, mu=0.5, center=center, torque_scale=SCALE).force_closure:
            grasps.append((contacts, center))
    return grasps


@pytest.mark.parametrize("seed", range(4))
def test_each_load_reach_is_the_linear_program_optimum(seed: int) -> None:
    for contacts, center in _random_closing_grasps(5, seed):
        wrenches = _wrenches(contacts, center, 0.5)
        expected = [_reach_by_linear_program(wrenches, load) for load in TRANSPORT_LOADS]
        np.testing.assert_allclose(load_reaches(wrenches), expected, rtol=1e-7, atol=1e-9)
        metrics = grasp_metrics(contacts, mu=0.5, center=center, torque_scale=SCALE)
        assert metrics.raw_res == pytest.approx(min(expected), rel=1e-7, abs=1e-9)


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 1.5])
def test_an_antipodal_pinch_resists_its_normal_force_or_friction(mu: float) -> None:
    # Two contacts on the x axis squeezing the centre: along x one normal force pushes alone
    # (reach 1, the whole grip); across it both contacts share the grip, each giving at most
    # mu times its half (reach mu; the cone's edges point along y and z here, so the octagon
    # reaches its full radius). A pinch spins about its axis, but resists every force.
    pinch = [Contact(position=[SCALE, 0.0, 0.0], normal=[-1.0, 0.0, 0.0]),
             Contact(position=[-SCALE, 0.0, 0.0], normal=[1.0, 0.0, 0.0])]
    wrenches = _wrenches(pinch, np.zeros(3), mu)
    np.testing.assert_allclose(load_reaches(wrenches), [1.0, mu, mu, 1.0, mu, mu], atol=1e-9)
    assert transport_resistance(wrenches) == pytest.approx(min(1.0, mu), abs=1e-9)
    assert not grasp_metrics(pinch, mu=mu, center=np.zeros(3), torque_scale=SCALE).force_closure


def test_a_frictionless_pinch_resists_no_sideways_load() -> None:
    pinch = [Contact(position=[SCALE, 0.0, 0.0], normal=[-1.0, 0.0, 0.0]),
             Contact(position=[-SCALE, 0.0, 0.0], normal=[1.0, 0.0, 0.0])]
    assert transport_resistance(_wrenches(pinch, np.zeros(3), 0.0)) == 0.0


@pytest.mark.parametrize("seed", range(3))
def test_it_lies_between_epsilon_and_the_gravity_support(seed: int) -> None:
    for contacts, center in _random_closing_grasps(8, seed):
        metrics = grasp_metrics(contacts, mu=0.5, center=center, torque_scale=SCALE)
        assert metrics.raw_eps - 1e-9 <= metrics.raw_res <= metrics.raw_sup + 1e-9


def test_a_ring_resists_sideways_loads_less_than_its_weight() -> None:
    # Three horizontal normals: the vertical load is friction's alone, while each contact
    # pushes sideways with its full normal force.
    ring = ring_contacts(3, radius=SCALE)
    metrics = grasp_metrics(ring, mu=0.5, center=np.zeros(3), torque_scale=SCALE)
    reaches = load_reaches(_wrenches(ring, np.zeros(3), 0.5))
    assert metrics.raw_res == pytest.approx(min(reaches[2], reaches[5]))
    assert min(reaches[[0, 1, 3, 4]]) > metrics.raw_res


def test_no_resistance_without_force_closure_in_the_metrics() -> None:
    metrics = grasp_metrics(ring_contacts(2, radius=SCALE), mu=0.0, center=np.zeros(3),
                            torque_scale=SCALE)
    assert not metrics.force_closure and metrics.raw_res == 0.0 and metrics.res == 0.0
