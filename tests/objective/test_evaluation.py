"""Each evaluation function equals its equation (paper Eqs. 6-8 and the CP baseline).

Outcomes are built by hand; the expected values are computed here from the grasp metrics of the
same contacts, with AR, CR and CP written out from their definitions.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspbo.grasp import (
    COLLISION_PENALTY,
    RAW_REFERENCES,
    Contact,
    MetricReferences,
    QualityWeights,
    force_closure,
    grasp_metrics,
)
from graspbo.objective import EVALUATION_KINDS, EvaluationFunction, make_evaluation
from graspbo.outcome import GraspOutcome

CENTER = np.array([0.1, 0.2, 0.3])
RADIUS = 0.04
LINKS = ("palm", "f0_proximal", "f0_distal", "f1_proximal", "f1_distal", "f2_proximal")


def random_contacts(rng: np.random.Generator, k: int) -> tuple[list[Contact], np.ndarray]:
    """``k`` contacts on a sphere about CENTER, normals roughly inward, and a hand Jacobian."""
    directions = rng.normal(size=(k, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    normals = -(directions + 0.3 * rng.normal(size=(k, 3)))
    contacts = [
        Contact(CENTER + RADIUS * d, n, force=1.0, finger=i % 3)
        for i, (d, n) in enumerate(zip(directions, normals, strict=True))
    ]
    return contacts, rng.normal(size=(3 * k, 6))


def make_outcome(
    contacts: list[Contact],
    jacobian: np.ndarray | None,
    *,
    n_colliding: int = 0,
    feasible: bool = True,
    failure: str | None = None,
) -> GraspOutcome:
    return GraspOutcome(
        feasible=feasible,
        infeasible_reason=None if feasible else "no_ik",
        colliding_links=LINKS[:n_colliding],
        true_contacts=tuple(contacts),
        true_jacobian=jacobian,
        object_center=CENTER,
        torque_scale=RADIUS,
        failure=failure,
    )


def expected_values(
    outcome: GraspOutcome, weights: QualityWeights, alpha: float, decay: float, mu: float
) -> dict[str, float]:
    """Every component and the four objectives, from the equations."""
    contacts = outcome.contacts
    metrics = grasp_metrics(
        contacts,
        mu=mu,
        center=outcome.object_center,
        torque_scale=outcome.torque_scale,
        hand_jacobian=outcome.hand_jacobian,
    )
    q_c = float(outcome.feasible and outcome.failure is None)
    q_f = float(force_closure(contacts, mu=mu, center=outcome.object_center)) if contacts else 0.0
    weighted = (
        weights.iso * metrics.iso
        + weights.eps * metrics.eps
        + weights.vol * metrics.vol
        + weights.uni * metrics.uni
        + weights.sup * metrics.sup
        + weights.res * metrics.res
    )
    q_m = weighted if q_f == 1.0 else 0.0  # quality is only computed for force closure
    n_j, n_c = len(outcome.colliding_links), len(contacts)
    ar = math.exp(-decay * n_j) if n_j > 0 else 0.0
    cr = 1.0 - math.exp(-decay * n_c)
    cp = COLLISION_PENALTY if n_j > 0 else 0.0
    return {
        "Q_c": q_c,
        "Q_f": q_f,
        "iso": metrics.iso,
        "eps": metrics.eps,
        "vol": metrics.vol,
        "uni": metrics.uni,
        "sup": metrics.sup,
        "res": metrics.res,
        "Q_m": q_m,
        "AR": ar,
        "CR": cr,
        "CP": cp,
        "n_j": n_j,
        "n_c": n_c,
        "simple": q_c * q_f * q_m,  # Eq. 7
        "cp": q_c * q_f * q_m if n_j == 0 else q_c * cp,
        "ar": q_c * q_f * (q_m + alpha * ar),  # Eq. 8
        "gr": q_c * (q_m + alpha * (ar + cr)),  # Eq. 6
    }


def check(outcome, weights, alpha, decay, mu) -> None:
    expected = expected_values(outcome, weights, alpha, decay, mu)
    for kind in EVALUATION_KINDS:
        evaluation = make_evaluation(kind, weights, alpha=alpha, decay=decay, mu=mu)(outcome)
        assert evaluation.kind == kind
        assert evaluation.y == pytest.approx(expected[kind], rel=1e-12, abs=1e-15)
        assert evaluation.y_simple == pytest.approx(expected["simple"], rel=1e-12, abs=1e-15)
        for name in ("Q_c", "Q_f", "iso", "eps", "vol", "uni", "sup", "res", "Q_m", "AR", "CR",
                     "CP"):
            assert getattr(evaluation, name) == pytest.approx(expected[name], rel=1e-12, abs=1e-15)
        assert (evaluation.n_j, evaluation.n_c) == (expected["n_j"], expected["n_c"])


simplex = st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6).filter(lambda w: sum(w) > 1e-3)


@settings(max_examples=120, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(0, 5),
    n_colliding=st.integers(0, len(LINKS)),
    state=st.sampled_from(["ok", "infeasible", "physics_nan", "object_lost"]),
    raw_weights=simplex,
    alpha=st.floats(0.0, 0.5),
    decay=st.floats(0.01, 1.0),
    mu=st.sampled_from([0.3, 0.5, 1.0]),
)
def test_every_function_equals_its_equation(
    seed, k, n_colliding, state, raw_weights, alpha, decay, mu
):
    rng = np.random.default_rng(seed)
    contacts, jacobian = random_contacts(rng, k) if k else ([], None)
    w1, w2, w3, w4, w5, _ = (w / sum(raw_weights) for w in raw_weights)
    weights = QualityWeights(w1, w2, w3, w4, w5, max(0.0, 1.0 - w1 - w2 - w3 - w4 - w5))
    outcome = make_outcome(
        contacts,
        jacobian,
        n_colliding=n_colliding,
        feasible=state != "infeasible",
        failure=state if state in ("physics_nan", "object_lost") else None,
    )
    check(outcome, weights, alpha, decay, mu)


def _force_closure_grasp(seed: int = 2) -> tuple[list[Contact], np.ndarray]:
    rng = np.random.default_rng(seed)
    while True:
        contacts, jacobian = random_contacts(rng, 4)
        metrics = grasp_metrics(
            contacts, mu=0.5, center=CENTER, torque_scale=RADIUS, hand_jacobian=jacobian
        )
        if metrics.force_closure and 0 < metrics.eps < 1 and metrics.iso > 0:
            return contacts, jacobian


def _open_grasp() -> tuple[list[Contact], np.ndarray]:
    """Three contacts all pushing down from the top: rank-6 grasp matrix, no force closure."""
    tops = np.array([[0.3, 0.0, 1.0], [-0.2, 0.3, 1.0], [-0.1, -0.3, 1.0]])
    tops /= np.linalg.norm(tops, axis=1, keepdims=True)
    contacts = [Contact(CENTER + RADIUS * d, -d) for d in tops]
    return contacts, np.random.default_rng(0).normal(size=(9, 6))


def test_paper_setting_on_a_force_closure_grasp():
    contacts, jacobian = _force_closure_grasp()
    outcome = make_outcome(contacts, jacobian, n_colliding=2)
    gr = make_evaluation("gr")(outcome)  # w2 = 1, alpha = lambda = 0.1
    assert gr.Q_f == 1.0 and gr.Q_m == gr.eps > 0
    assert gr.y == pytest.approx(gr.eps + 0.1 * (math.exp(-0.2) + 1 - math.exp(-0.4)))
    assert make_evaluation("cp")(outcome).y == pytest.approx(COLLISION_PENALTY)
    assert make_evaluation("simple")(outcome).y == pytest.approx(gr.eps)
    check(outcome, QualityWeights(), 0.1, 0.1, 0.5)


def test_without_force_closure_the_quality_is_zero_but_the_heuristics_guide():
    contacts, jacobian = _open_grasp()
    outcome = make_outcome(contacts, jacobian, n_colliding=1)
    weights = QualityWeights(iso=0.5, eps=0.0, vol=0.25, uni=0.25)
    by_kind = {k: make_evaluation(k, weights)(outcome) for k in EVALUATION_KINDS}
    gr = by_kind["gr"]
    assert gr.Q_f == 0.0 and gr.iso > 0 and gr.vol > 0 and gr.uni > 0  # metrics are kept...
    assert gr.Q_m == 0.0  # ...but the quality of a grasp without force closure is 0
    assert by_kind["simple"].y == 0.0 and by_kind["ar"].y == 0.0
    assert by_kind["cp"].y == pytest.approx(COLLISION_PENALTY)
    assert gr.y == pytest.approx(0.1 * (math.exp(-0.1) + 1.0 - math.exp(-0.3)))
    assert gr.reason is not None and "wrench space" in gr.reason
    check(outcome, weights, 0.1, 0.1, 0.5)


@pytest.mark.parametrize(
    ("feasible", "failure", "reason"),
    [(False, None, "no_ik"), (True, "physics_nan", "physics_nan")],
)
def test_an_infeasible_or_failed_outcome_scores_zero_everywhere(feasible, failure, reason):
    contacts, jacobian = _force_closure_grasp()
    outcome = make_outcome(contacts, jacobian, n_colliding=3, feasible=feasible, failure=failure)
    for kind in EVALUATION_KINDS:
        evaluation = make_evaluation(kind)(outcome)
        assert evaluation.Q_c == 0.0 and evaluation.y == 0.0 and evaluation.y_simple == 0.0
        assert evaluation.Q_f == 1.0 and evaluation.n_j == 3  # components are still recorded
        assert evaluation.reason == reason


def test_the_sensed_contacts_are_the_ones_scored():
    true_contacts, true_jacobian = _force_closure_grasp()
    tactile_contacts, tactile_jacobian = _open_grasp()
    outcome = GraspOutcome(
        feasible=True,
        true_contacts=tuple(true_contacts),
        true_jacobian=true_jacobian,
        tactile_contacts=tuple(tactile_contacts),
        tactile_jacobian=tactile_jacobian,
        sensing="tactile",
        object_center=CENTER,
        torque_scale=RADIUS,
    )
    evaluation = make_evaluation("gr")(outcome)
    assert evaluation.Q_f == 0.0 and evaluation.n_c == 3
    check(outcome, QualityWeights(), 0.1, 0.1, 0.5)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_colliding=st.integers(0, len(LINKS)))
def test_orderings_between_the_functions(seed, n_colliding):
    rng = np.random.default_rng(seed)
    contacts, jacobian = random_contacts(rng, int(rng.integers(1, 6)))
    outcome = make_outcome(contacts, jacobian, n_colliding=n_colliding)
    y = {k: make_evaluation(k)(outcome).y for k in EVALUATION_KINDS}
    assert y["cp"] <= y["simple"] <= y["ar"] <= y["simple"] + 0.1
    assert y["simple"] <= y["gr"] <= y["simple"] + 0.2  # alpha (AR + CR) <= 2 alpha
    assert COLLISION_PENALTY <= y["cp"] <= 1.0


def test_evaluation_record_is_json_ready():
    contacts, jacobian = _force_closure_grasp()
    evaluation = make_evaluation("ar")(make_outcome(contacts, jacobian))
    record = json.loads(json.dumps(evaluation.as_dict(), allow_nan=False))
    assert record["y"] == evaluation.y and record["kind"] == "ar" and record["n_c"] == 4
    assert set(record) >= {"y_simple", "Q_c", "Q_f", "iso", "eps", "vol", "uni", "Q_m"}
    assert set(record) >= {"AR", "CR", "CP", "n_j", "n_c", "reason"}


def test_description_names_every_constant():
    function = make_evaluation("gr", QualityWeights.single("uni"), alpha=0.2, decay=0.3, mu=0.7)
    assert function.to_dict() == {
        "kind": "gr",
        "weights": [0.0, 0.0, 0.0, 1.0],
        "alpha": 0.2,
        "decay": 0.3,
        "mu": 0.7,
        "edges": 8,
        "references": RAW_REFERENCES.as_dict(),
        "count": "taxels",
    }


def test_contact_count_chooses_what_n_c_counts():
    contacts, jacobian = _force_closure_grasp()
    outcome = make_outcome(contacts, jacobian)
    taxels = make_evaluation("gr")(outcome)
    fingertips = make_evaluation("gr", count="contacts")(outcome)
    assert taxels.n_c == outcome.n_fingertip_contacts
    assert fingertips.n_c == len(outcome.contacts)
    with pytest.raises(ValueError, match="n_c counts"):
        make_evaluation("gr", count="links")  # type: ignore[arg-type]  # the error under test


def test_references_normalize_the_metrics_and_keep_the_raw_values():
    contacts, jacobian = _force_closure_grasp()
    outcome = make_outcome(contacts, jacobian)
    raw = make_evaluation("simple")(outcome)
    references = MetricReferences(iso=2 * raw.raw_iso, eps=2 * raw.raw_eps,
                                  vol=2 * raw.raw_vol, uni=2 * raw.raw_uni)
    halved = make_evaluation("simple", references=references)(outcome)
    for name in ("iso", "eps", "vol", "uni"):
        assert getattr(raw, f"raw_{name}") > 0.0
        assert getattr(halved, f"raw_{name}") == getattr(raw, f"raw_{name}")
        assert getattr(halved, name) == pytest.approx(0.5)
    assert halved.eps == pytest.approx(0.5) and halved.y_simple == pytest.approx(0.5)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"kind": "best"}, "unknown evaluation function"),
        ({"kind": "gr", "weights": (0, 1, 0, 0)}, "QualityWeights"),
        ({"kind": "gr", "alpha": -0.1}, "alpha"),
        ({"kind": "gr", "decay": 0.0}, "decay"),
        ({"kind": "gr", "mu": float("nan")}, "mu"),
        ({"kind": "gr", "edges": 2}, "edges"),
    ],
)
def test_invalid_functions_are_refused(arguments, message):
    with pytest.raises(ValueError, match=message):
        EvaluationFunction(**arguments)


def test_the_transport_resistance_is_recorded_raw_and_normalized_and_weighted():
    contacts, jacobian = _force_closure_grasp()
    outcome = make_outcome(contacts, jacobian)
    raw = make_evaluation("simple", QualityWeights.single("res"))(outcome)
    assert 0.0 < raw.raw_res <= raw.raw_sup and raw.res == raw.raw_res == raw.Q_m
    references = MetricReferences(iso=1.0, eps=1.0, vol=1.0, uni=1.0, res=4 * raw.raw_res)
    scaled = make_evaluation("simple", QualityWeights.single("res"),
                             references=references)(outcome)
    assert scaled.raw_res == raw.raw_res and scaled.res == pytest.approx(0.25)
    assert scaled.Q_m == pytest.approx(0.25)
    assert make_evaluation("simple")(outcome).as_dict()["raw_res"] == raw.raw_res
