"""Q_m weights fitted to lift outcomes: recovery of known weights, AUC, grouped folds, refusals."""

from __future__ import annotations

import numpy as np
import pytest
from lift_store import TRUE_A, TRUE_B, TRUE_WEIGHTS, write_lift_store
from scipy import special, stats

from graspbo.experiments.weight_fit import (
    MIN_OUTCOMES,
    InsufficientDataError,
    LiftOutcomes,
    auc,
    fit_weights,
    format_weights,
    grouped_folds,
    lift_outcomes,
)
from graspbo.grasp import QualityWeights


@pytest.fixture(scope="module")
def lift_store(tmp_path_factory):
    store = write_lift_store(tmp_path_factory.mktemp("lifts") / "runs.db", runs=30, attempts=2)
    yield store
    store.close()


def test_outcomes_are_read_from_lift_and_robustness_runs(lift_store) -> None:
    outcomes = lift_outcomes(lift_store)
    # 30 runs x (7 robustness grasps + 1 lift-real grasp) x 2 attempts + 1 lift-touching each
    assert outcomes.features.shape == (30 * (8 * 2 + 1), 4)
    assert outcomes.n_grasps == 30 * 8
    assert outcomes.excluded == 30  # the lift-touching lift of a grasp without force closure
    # The lift-touching lift of the last grasp joins that grasp's lift-real attempts.
    assert np.bincount(outcomes.groups).max() == 3


def test_fit_recovers_known_weights_and_beats_single_metrics(lift_store) -> None:
    result = fit_weights(lift_outcomes(lift_store), replicates=300)
    model = result.fitted.model
    assert model.weights == pytest.approx(TRUE_WEIGHTS, abs=0.08)
    assert model.intercept == pytest.approx(TRUE_A, abs=1.5)
    assert model.slope == pytest.approx(TRUE_B, abs=3.0)
    for single in result.singles:
        assert single.delta_log_loss is not None and single.delta_auc is not None
        assert single.delta_log_loss.high < 0.0, single.name
        assert single.delta_auc.low > 0.0, single.name
        assert single.delta_log_loss.estimate == pytest.approx(
            result.fitted.log_loss - single.log_loss)
    QualityWeights.parse(result.weights_line())  # sums to 1 within the parser's tolerance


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
    return LiftOutcomes(np.random.default_rng(0).uniform(size=(n, 4)), success, np.arange(n))


@pytest.mark.parametrize(("outcomes", "message"), [
    (_outcomes(MIN_OUTCOMES - 1, np.arange(MIN_OUTCOMES - 1) % 2 == 0), "at least 20"),
    (_outcomes(40, np.ones(40, dtype=bool)), "all 40 lift outcomes are lifts"),
    (_outcomes(40, np.zeros(40, dtype=bool)), "are drops"),
    (LiftOutcomes(np.zeros((30, 4)), np.arange(30) % 2 == 0, np.arange(30) % 3),
     "one grasp per fold"),
])
def test_too_few_outcomes_are_refused(outcomes: LiftOutcomes, message: str) -> None:
    with pytest.raises(InsufficientDataError, match=message):
        fit_weights(outcomes)


def test_written_weights_sum_to_one() -> None:
    assert format_weights((1 / 3, 1 / 3, 1 / 3, 0.0)) == "0.3334,0.3333,0.3333,0.0000"
    assert format_weights((0.0, 1.0, 0.0, 0.0)) == "0.0000,1.0000,0.0000,0.0000"
