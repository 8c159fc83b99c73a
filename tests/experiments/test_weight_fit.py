"""Q_m weights fitted to lift outcomes: recovery of known weights (also when the objects
confound them), AUC within objects, grouped folds, refusals."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from lift_store import CONFOUNDED, TRUE_A, TRUE_B, TRUE_WEIGHTS, add_transports, write_lift_store
from scipy import special, stats

from graspbo.choices import METRIC_NAMES, QUALITY_TERMS
from graspbo.experiments.lift_data import (
    FRESH_RUN,
    NOT_THE_GRASPS,
    InsufficientDataError,
    LiftOutcomes,
    join_outcomes,
    lift_outcomes,
    run_test,
)
from graspbo.experiments.lift_model import auc, fit_lift_model, grouped_folds
from graspbo.experiments.weight_fit import (
    MIN_OUTCOMES,
    compare_metrics,
    fit_weights,
    format_weights,
)
from graspbo.grasp import QualityWeights
from graspbo.store import TrialRecord


@pytest.fixture(scope="module")
def lift_store(tmp_path_factory):
    store = write_lift_store(tmp_path_factory.mktemp("lifts") / "runs.db", runs=30, attempts=2)
    yield store
    store.close()


def test_outcomes_are_read_from_lift_and_robustness_runs(lift_store) -> None:
    outcomes = lift_outcomes(lift_store)
    # 30 runs x (7 robustness grasps + 1 lift-real grasp) x 2 attempts + 1 lift-touching each
    assert outcomes.features.shape == (30 * (8 * 2 + 1), 4)
    assert outcomes.terms == METRIC_NAMES  # the store's trials predate the gravity support
    assert outcomes.n_grasps == 30 * 8
    assert outcomes.excluded == 30  # the lift-touching lift of a grasp without force closure
    # The lift-touching lift of the last grasp joins that grasp's lift-real attempts.
    assert np.bincount(outcomes.groups).max() == 3


def test_fit_recovers_known_weights_and_beats_single_metrics(lift_store) -> None:
    result = fit_weights(lift_outcomes(lift_store), replicates=300)
    model = result.fitted.model
    assert result.object_names == ("thing",)
    assert model.weights == pytest.approx(TRUE_WEIGHTS, abs=0.08)
    assert model.intercepts[0] == pytest.approx(TRUE_A, abs=1.5)
    assert model.slope == pytest.approx(TRUE_B, abs=3.0)
    assert model.favours_weights
    for single in result.singles:
        assert single.delta_log_loss is not None and single.delta_auc is not None
        assert single.delta_log_loss.high < 0.0, single.name
        assert single.delta_auc.low > 0.0, single.name
        assert single.delta_log_loss.estimate == pytest.approx(
            result.fitted.log_loss - single.log_loss)
    QualityWeights.parse(result.weights_line())  # sums to 1 within the parser's tolerance
    assert result.weights_line().count(",") == 3  # four weights, as the store has four terms


def test_a_store_with_the_support_fits_five_weights(tmp_path) -> None:
    truth = (0.0, 0.3, 0.0, 0.0, 0.7)
    with write_lift_store(tmp_path / "runs.db", runs=30, attempts=2, weights=truth) as store:
        outcomes = lift_outcomes(store)
    # the store's trials predate the transport resistance
    assert outcomes.terms == QUALITY_TERMS[:5] and outcomes.features.shape[1] == 5
    result = fit_weights(outcomes, replicates=200)
    assert result.fitted.model.weights == pytest.approx(truth, abs=0.1)
    assert [single.name for single in result.singles] == list(QUALITY_TERMS[:5])
    for single in result.singles:
        assert single.delta_auc is not None and single.delta_auc.low > 0.0, single.name
    written = QualityWeights.parse(result.weights_line())
    assert written.sup == pytest.approx(truth[-1], abs=0.1)
    assert written.as_tuple() == pytest.approx(result.fitted.model.weights, abs=1e-4)


@pytest.fixture(scope="module")
def confounded(tmp_path_factory):
    path = tmp_path_factory.mktemp("confounded") / "runs.db"
    with write_lift_store(path, runs=80, attempts=3, objects=CONFOUNDED) as store:
        yield lift_outcomes(store)


def test_objects_that_confound_the_metrics_do_not_fool_the_fit(confounded) -> None:
    assert confounded.object_names == ("brick", "can")
    result = fit_weights(confounded, replicates=300)
    model = result.fitted.model
    assert model.weights == pytest.approx(TRUE_WEIGHTS, abs=0.1)
    assert model.slope == pytest.approx(TRUE_B, abs=4.0)
    brick, can = (a for name, a, _ in CONFOUNDED)
    assert model.intercepts == pytest.approx((brick, can), abs=2.5)
    for single in result.singles:
        assert single.delta_auc is not None and single.delta_auc.low > 0.0, single.name
    # The same outcomes with the objects merged: the brick's high metrics and rare lifts make
    # the metrics look harmful, and the fit, held to a non-negative slope, learns nothing.
    blind = fit_lift_model(confounded.features, confounded.success,
                           np.zeros(confounded.success.size, dtype=int))
    assert blind.slope < 0.5 * TRUE_B


def test_one_objects_outcomes_alone(confounded) -> None:
    can = confounded.of_object("can")
    assert can.object_names == ("can",) and set(can.objects) == {0}
    assert can.success.size == int((confounded.objects == 1).sum())
    assert (can.excluded, confounded.excluded) == (40, 80)  # one lift without closure a run
    np.testing.assert_array_equal(can.features, confounded.features[confounded.objects == 1])
    with pytest.raises(InsufficientDataError, match="no lift outcomes of object 'mug'"):
        confounded.of_object("mug")


def test_metrics_that_predict_drops_give_no_weights(tmp_path) -> None:
    with write_lift_store(tmp_path / "runs.db", runs=20, b=-TRUE_B, a=-TRUE_A) as store:
        result = fit_weights(lift_outcomes(store), replicates=50)
    assert result.fitted.model.slope == 0.0 and not result.fitted.model.favours_weights
    for single in result.singles:
        if single.name in ("iso", "uni"):  # the metrics of nonzero true weight
            assert single.model.slope == 0.0
            assert single.auc == pytest.approx(0.5)  # a zero slope ranks every grasp alike


def test_unseen_objects_get_the_default_intercept() -> None:
    rng = np.random.default_rng(1)
    features = rng.uniform(size=(200, 4))
    objects = np.repeat([0, 2], 100)  # object 1 has no outcomes
    success = rng.uniform(size=200) < special.expit(np.where(objects == 0, -1.0, 1.0)
                                                    + 2.0 * features[:, 0])
    model = fit_lift_model(features, success, objects, n_objects=3)
    assert np.isnan(model.intercepts[1])
    assert model.default_intercept == pytest.approx(np.nanmean(model.intercepts))
    quality = features[:3] @ np.asarray(model.weights)
    expected = special.expit(model.default_intercept + model.slope * quality)
    for unseen in (1, 7):
        got = model.probability(features[:3], np.full(3, unseen))
        np.testing.assert_allclose(got, expected, rtol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_auc_is_the_mann_whitney_statistic(seed: int) -> None:
    rng = np.random.default_rng(seed)
    scores = np.round(rng.normal(size=60), 1)  # many ties
    success = rng.uniform(size=60) < special.expit(2 * scores)
    lifts, drops = scores[success], scores[~success]
    u = stats.mannwhitneyu(lifts, drops).statistic
    assert auc(scores, success) == pytest.approx(u / (lifts.size * drops.size), rel=1e-12)
    pairwise = (np.sign(lifts[:, None] - drops[None, :]) + 1).mean() / 2
    assert auc(scores, success) == pytest.approx(pairwise, rel=1e-12)


def test_weighted_auc_counts_repeated_outcomes() -> None:
    rng = np.random.default_rng(3)
    scores, success = rng.normal(size=30), rng.uniform(size=30) < 0.5
    counts = rng.integers(0, 4, 30)
    repeated = auc(np.repeat(scores, counts), np.repeat(success, counts))
    assert auc(scores, success, counts.astype(float)) == pytest.approx(repeated, rel=1e-12)
    assert np.isnan(auc(scores, np.ones(30, dtype=bool)))


def test_auc_within_objects_counts_only_same_object_pairs() -> None:
    rng = np.random.default_rng(4)
    scores, success = rng.normal(size=80), rng.uniform(size=80) < 0.6
    objects = rng.integers(0, 3, 80)
    per_object = [(auc(scores[objects == o], success[objects == o]),
                   success[objects == o].sum() * (~success[objects == o]).sum())
                  for o in range(3)]
    expected = sum(a * p for a, p in per_object) / sum(p for _, p in per_object)
    assert auc(scores, success, strata=objects) == pytest.approx(expected, rel=1e-12)
    shifted = scores + 10.0 * objects  # a per-object shift changes no within-object pair
    assert auc(shifted, success, strata=objects) == pytest.approx(expected, rel=1e-12)
    assert auc(shifted, success) != pytest.approx(expected)
    assert auc(scores, success, strata=np.zeros(80)) == pytest.approx(auc(scores, success))


def test_folds_never_split_a_grasps_attempts() -> None:
    rng = np.random.default_rng(0)
    groups = np.repeat(rng.permutation(50), rng.integers(1, 6, 50))
    fold = grouped_folds(groups, 5, seed=1)
    for group in np.unique(groups):
        assert np.unique(fold[groups == group]).size == 1
    sizes = np.bincount(fold, minlength=5)
    assert sizes.min() > 0 and sizes.max() - sizes.min() <= 5
    with pytest.raises(ValueError, match="one grasp per fold"):
        grouped_folds(np.arange(3), 5)


def _outcomes(n: int, success: np.ndarray) -> LiftOutcomes:
    return LiftOutcomes(np.random.default_rng(0).uniform(size=(n, len(QUALITY_TERMS))), success,
                        np.arange(n),
                        np.zeros(n, dtype=int), ("thing",))


@pytest.mark.parametrize(("outcomes", "message"), [
    (_outcomes(MIN_OUTCOMES - 1, np.arange(MIN_OUTCOMES - 1) % 2 == 0), "at least 20"),
    (_outcomes(40, np.ones(40, dtype=bool)), "all 40 lift outcomes are lifts"),
    (_outcomes(40, np.zeros(40, dtype=bool)), "are drops"),
    (LiftOutcomes(np.zeros((30, len(QUALITY_TERMS))), np.arange(30) % 2 == 0, np.arange(30) % 3,
                  np.zeros(30, dtype=int), ("thing",)), "one grasp per fold"),
])
def test_too_few_outcomes_are_refused(outcomes: LiftOutcomes, message: str) -> None:
    with pytest.raises(InsufficientDataError, match=message):
        fit_weights(outcomes)


def test_written_weights_sum_to_one() -> None:
    assert format_weights((1 / 3, 1 / 3, 1 / 3, 0.0)) == "0.3334,0.3333,0.3333,0.0000"
    assert format_weights((0.0, 1.0, 0.0, 0.0)) == "0.0000,1.0000,0.0000,0.0000"


def test_outcomes_name_one_term_per_feature_column() -> None:
    with pytest.raises(ValueError, match="5 feature columns for 4 terms"):
        LiftOutcomes(np.zeros((4, 5)), np.zeros(4, dtype=bool), np.arange(4),
                     np.zeros(4, dtype=int), ("thing",), terms=METRIC_NAMES)


def test_transport_outcomes_are_read_apart_from_the_lifts(tmp_path) -> None:
    with write_lift_store(tmp_path / "runs.db", runs=4, grasps=4, attempts=2) as store:
        lifts = lift_outcomes(store)
        assert lifts.test == "lift"
        expected = add_transports(store, lambda trial: trial % 2 == 0)
        transports = lift_outcomes(store)  # the transports when the store holds any
        assert transports.test == "transport" and transports.success.size == expected
        assert transports.success.tolist() == [True, False] * 8  # trials 0-3 closed, of 4 runs
        again = lift_outcomes(store, "lift")
        assert again.test == "lift"
        assert again.success.tolist() == lifts.success.tolist()
        assert lifts.of_object("thing").test == "lift"
        assert transports.of_object("thing").test == "transport"


def test_a_child_run_of_an_unknown_test_is_refused(tmp_path) -> None:
    with write_lift_store(tmp_path / "runs.db", runs=1, grasps=2, attempts=1) as store:
        store.create_run("camp/cell0/s0/fresh", {"kind": FRESH_RUN, "test": "throw"})
        with pytest.raises(ValueError, match="unknown test 'throw'"):
            lift_outcomes(store)
    assert run_test({}) == "lift" and run_test({"test": "transport"}) == "transport"


def test_a_fit_names_the_test_of_its_outcomes(tmp_path) -> None:
    with write_lift_store(tmp_path / "runs.db", runs=10, attempts=1) as store:
        add_transports(store, lambda trial: trial < 4)
        result = fit_weights(lift_outcomes(store), replicates=20)
    assert result.test == "transport"
    assert result.n_lifts == 4 * 10  # trials 0-3 of each run carried, all closing


def test_a_carry_the_arm_could_not_follow_is_left_out(tmp_path) -> None:
    with write_lift_store(tmp_path / "runs.db", runs=2, grasps=4, attempts=1) as store:
        add_transports(store, lambda trial: True)
        before = lift_outcomes(store)
        store.append_trial("camp/cell0/s0/fresh", TrialRecord(
            index=99, phase="init", x=(0.0,), y=0.0,
            components={"trial": 0, "attempt": 102, "success": False,
                        "reason": NOT_THE_GRASPS[0]}))
        after = lift_outcomes(store)
    assert after.success.tolist() == before.success.tolist()
    assert after.excluded == before.excluded + 1


def test_outcomes_of_several_stores_join_by_object_name(tmp_path) -> None:
    with write_lift_store(tmp_path / "a.db", runs=2, grasps=3, attempts=1,
                          objects=CONFOUNDED) as store:
        brick_and_can = lift_outcomes(store)
    with write_lift_store(tmp_path / "b.db", runs=1, grasps=3, attempts=1,
                          weights=(0.25, 0.25, 0.25, 0.25, 0.0)) as store:
        thing = lift_outcomes(store)  # another object, and the support recorded too
    joined = join_outcomes([brick_and_can, thing])
    assert joined.object_names == ("brick", "can", "thing")
    assert joined.terms == METRIC_NAMES  # the terms both hold
    assert joined.success.size == brick_and_can.success.size + thing.success.size
    assert joined.n_grasps == brick_and_can.n_grasps + thing.n_grasps  # grasps kept apart
    names = [joined.object_names[i] for i in joined.objects]
    assert names == [brick_and_can.object_names[i] for i in brick_and_can.objects] + \
        ["thing"] * thing.success.size
    assert np.array_equal(joined.features[-thing.success.size:], thing.features[:, :4])
    with pytest.raises(ValueError, match="different tests"):
        join_outcomes([thing, dataclasses.replace(thing, test="transport")])
    with pytest.raises(ValueError, match="no outcomes"):
        join_outcomes([])


def test_comparing_two_metrics_finds_the_one_the_outcomes_follow(lift_store) -> None:
    outcomes = lift_outcomes(lift_store)  # drawn from 0.6 iso + 0.4 uni
    log_loss_delta, auc_delta = compare_metrics(outcomes, "iso", "eps", replicates=200)
    assert log_loss_delta.high < 0.0 and auc_delta.low > 0.0
    same = compare_metrics(outcomes, "uni", "uni", replicates=50)
    assert (same[0].estimate, same[1].estimate) == (0.0, 0.0)
    with pytest.raises(ValueError, match="no metric 'res'"):
        compare_metrics(outcomes, "res", "sup")  # the store predates both


def test_a_checks_lifts_in_the_other_engine_are_not_outcomes_of_the_grasps_metrics(
        tmp_path) -> None:
    from graspbo.store import RunStore

    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize", "object": "thing"}, 0)
        store.append_trial("r", TrialRecord(index=0, phase="bo", x=(0.0,), y=0.5, components={
            **dict.fromkeys(METRIC_NAMES, 0.5), "Q_f": 1.0}))
        store.create_run("r/robustness", {"kind": "robustness", "run": "r",
                                          "other_engine": "mujoco"})
        for index, (engine, held) in enumerate([(None, True), (None, False),
                                                ("mujoco", False), ("mujoco", False)]):
            components = {"trial": 0, "attempt": 1 + index % 2, "success": held}
            if engine is not None:
                components["engine"] = engine
            store.append_trial("r/robustness", TrialRecord(
                index=index, phase="init", x=(0.0,), y=float(held), components=components))
        outcomes = lift_outcomes(store)
    assert outcomes.success.tolist() == [True, False]  # the run engine's two attempts
