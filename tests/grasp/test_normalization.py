"""Fixed metric references: normalization, the surface-triple best and the box surface."""

from __future__ import annotations

import numpy as np
import pytest
from grasp_helpers import ring_contacts
from hypothesis import given
from hypothesis import strategies as st

from graspbo.grasp import RAW_REFERENCES, Contact, MetricReferences, grasp_metrics
from graspbo.grasp.normalization import box_surface, surface_triple_references

ORIGIN = np.zeros(3)
REFERENCES = MetricReferences(iso=0.5, eps=0.4, vol=0.2, uni=0.36, sup=0.8, source="test")


@given(raw=st.floats(0.0, 10.0), reference=st.floats(1e-6, 10.0))
def test_normalize_is_the_clipped_ratio(raw: float, reference: float) -> None:
    references = MetricReferences(reference, reference, reference, reference)
    value = references.normalize("eps", raw)
    assert 0.0 <= value <= 1.0
    assert value == pytest.approx(min(1.0, raw / reference))


def test_normalized_metrics_are_the_raw_ones_over_the_references() -> None:
    contacts = ring_contacts(3)
    raw = grasp_metrics(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05)
    scaled = grasp_metrics(contacts, mu=0.5, center=ORIGIN, torque_scale=0.05,
                           references=REFERENCES)
    for name in ("iso", "eps", "vol", "uni", "sup"):
        assert getattr(raw, name) == getattr(raw, f"raw_{name}")  # RAW_REFERENCES: unchanged
        assert getattr(scaled, f"raw_{name}") == getattr(raw, f"raw_{name}")
        expected = min(1.0, getattr(raw, f"raw_{name}") / getattr(REFERENCES, name))
        assert getattr(scaled, name) == pytest.approx(expected)
    # The symmetric grasp's raw epsilon (0.276) stays below the 0.4 reference: not clipped.
    assert scaled.eps == pytest.approx(raw.raw_eps / 0.4) and scaled.eps < 1.0


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_references_must_be_finite_and_positive(bad: float) -> None:
    with pytest.raises(ValueError, match="eps"):
        MetricReferences(iso=1.0, eps=bad, vol=1.0, uni=1.0)


def test_references_round_trip_through_a_dict() -> None:
    assert MetricReferences.from_dict(REFERENCES.as_dict()) == REFERENCES
    assert RAW_REFERENCES.eps == 1.0 and RAW_REFERENCES.sup == 1.0
    # references stored before the gravity support normalize it by 1 (its raw value)
    older = {k: v for k, v in REFERENCES.as_dict().items() if k != "sup"}
    assert MetricReferences.from_dict(older).sup == 1.0


def _sphere(n: int, radius: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return radius * directions, -directions


def test_triple_best_is_the_best_of_the_same_triples_scored_one_by_one() -> None:
    points, normals = _sphere(40, 0.05, seed=1)
    best = surface_triple_references(points, normals, center=ORIGIN, torque_scale=0.05,
                                     mu=0.5, edges=8, n_triples=25, seed=3)
    # The same draw, scored independently through grasp_metrics on Contact objects.
    rng = np.random.default_rng(3)
    triples = [rng.choice(len(points), size=3, replace=False) for _ in range(25)]
    scored = [grasp_metrics([Contact(position=points[i], normal=normals[i]) for i in t],
                            mu=0.5, center=ORIGIN, torque_scale=0.05) for t in triples]
    assert best.iso == pytest.approx(max(m.raw_iso for m in scored), rel=1e-9)
    assert best.eps == pytest.approx(max(m.raw_eps for m in scored), rel=1e-9)
    assert best.vol == pytest.approx(max(m.raw_vol for m in scored), rel=1e-9)
    assert best.sup == pytest.approx(max(m.raw_sup for m in scored), rel=1e-9)
    assert best.sup > 0.0
    assert best.n_force_closure == sum(m.force_closure for m in scored)


def test_triple_best_on_a_sphere_approaches_the_symmetric_equator_grasp() -> None:
    ideal = grasp_metrics(ring_contacts(3), mu=0.5, center=ORIGIN, torque_scale=0.05)
    points, normals = _sphere(300, 0.05, seed=2)
    best = surface_triple_references(points, normals, center=ORIGIN, torque_scale=0.05,
                                     mu=0.5, edges=8, n_triples=600, seed=0)
    assert 0.7 * ideal.raw_eps < best.eps <= ideal.raw_eps * 1.02


def test_too_few_points_are_refused() -> None:
    with pytest.raises(ValueError, match="n >= 3"):
        surface_triple_references(np.zeros((2, 3)), np.ones((2, 3)), center=ORIGIN,
                                  torque_scale=0.05, mu=0.5, edges=8)


def test_box_surface_lies_on_the_touchable_faces_with_inward_normals() -> None:
    lower, upper = np.array([-0.02, -0.03, 0.0]), np.array([0.02, 0.03, 0.1])
    points, normals = box_surface(lower, upper, n_per_face=50)
    assert points.shape == normals.shape == (250, 3)
    assert np.all(points >= lower - 1e-12) and np.all(points <= upper + 1e-12)
    center = (lower + upper) / 2.0
    on_face = np.isclose(points, lower) | np.isclose(points, upper)
    assert np.all(on_face.sum(axis=1) >= 1)
    assert not np.any(np.isclose(points[:, 2], 0.0) & (normals[:, 2] > 0))  # no bottom face
    assert np.all(np.einsum("ij,ij->i", normals, center - points) > 0.0)
