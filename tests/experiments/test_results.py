"""Statistics of the report against independent computations, and the table layout."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspbo.experiments.report import campaign_heading
from graspbo.experiments.results import (
    CampaignData,
    Optimization,
    best_so_far_band,
    mean_ci,
    time_to_threshold,
    transfer_successes,
    weights_from_successes,
)
from graspbo.experiments.tables import ablation_table, cell, metrics_table, transfer_table
from graspbo.grasp import QualityWeights
from graspbo.store import TrialRecord


def _trial(index: int, y: float, seconds: float = 1.0, **components) -> TrialRecord:
    return TrialRecord(index=index, phase="init", x=(0.0,), y=y,
                       components={"y_simple": y, **components},
                       timings={"simulation": seconds / 2, "optimizer": seconds / 2})


def _optimization(label: str, ys: list[float], *, rep: int = 0, weights=(0, 1, 0, 0),
                  obj: str = "mustard_bottle", lifts: tuple[float, ...] = ()) -> Optimization:
    trials = tuple(_trial(i, y) for i, y in enumerate(ys))
    lift = tuple(_trial(i, v) for i, v in enumerate(lifts))
    return Optimization(run=f"c/{obj}/{label}/r{rep}", cell=f"{obj}/{label}/{weights}",
                        label=label, object=obj, mode="free", objective="gr",
                        weights=tuple(float(w) for w in weights), world="ideal", rep=rep,
                        seed=rep, n_init=1, trials=trials, finished=True, lift_real=lift)


def test_mean_ci_matches_the_textbook_t_interval() -> None:
    values = [0.2, 0.4, 0.9, 0.5]
    mean, half = mean_ci(values)
    # t(0.975, 3) = 3.182446305...; sample sd of these values by hand.
    sd = math.sqrt(sum((v - 0.5) ** 2 for v in values) / 3)
    assert mean == pytest.approx(0.5)
    assert half == pytest.approx(3.182446305284263 * sd / 2)
    assert math.isnan(mean_ci([0.3])[1])


@settings(max_examples=50, deadline=None)
@given(st.lists(st.lists(st.floats(0, 1), min_size=4, max_size=4), min_size=2, max_size=6))
def test_band_is_monotone_and_brackets_the_mean(curves) -> None:
    band = best_so_far_band([np.array(c) for c in curves])
    assert np.all(np.diff(band.mean) >= -1e-12)
    assert np.all(band.lower <= band.mean + 1e-12) and np.all(band.mean <= band.upper + 1e-12)
    best = np.maximum.accumulate(np.array(curves), axis=1)
    np.testing.assert_allclose(band.mean, best.mean(axis=0))
    assert band.mean[-1] == pytest.approx(np.mean([max(c) for c in curves]))


@settings(max_examples=50, deadline=None)
@given(st.lists(st.lists(st.floats(0, 1), min_size=3, max_size=3), min_size=2, max_size=4))
def test_band_stays_in_the_score_range(curves) -> None:
    band = best_so_far_band([np.array(c) for c in curves])
    assert np.all(band.lower >= 0.0) and np.all(band.upper <= 1.0)
    assert best_so_far_band([np.array([0.0, 1.0]), np.array([1.0, 1.0])]).lower[0] == 0.0


def test_time_to_threshold_counts_seconds_until_the_first_good_trial() -> None:
    trials = [_trial(0, 0.1, 2.0), _trial(1, 0.5, 3.0), _trial(2, 0.7, 4.0), _trial(3, 0.9)]
    assert time_to_threshold(trials) == pytest.approx(9.0)  # strictly above 0.5
    assert time_to_threshold(trials[:2]) is None


def test_weights_from_successes_are_shares_that_validate() -> None:
    weights = weights_from_successes({"iso": 8, "eps": 9, "vol": 5, "uni": 9})
    np.testing.assert_allclose(weights, [8 / 31, 9 / 31, 5 / 31, 9 / 31])
    QualityWeights(*weights)
    with pytest.raises(ValueError, match="no successful lift"):
        weights_from_successes(dict.fromkeys(("iso", "eps", "vol", "uni"), 0))


def test_ablation_table_shows_ours_next_to_the_paper() -> None:
    data = CampaignData("c", {"preset": "ablation", "n_init": 1, "iterations": 2}, [
        _optimization("y_gr FM", [0.1, 0.6, 0.3], rep=0),
        _optimization("y_gr FM", [0.2, 0.2, 0.8], rep=1),
    ])
    table = ablation_table(data)
    assert table.header[-1] == "y_gr FM"
    assert table.rows[0][-1] == cell("0.700", "0.657")
    assert table.rows[1][-1] == cell("0.800", "0.935")
    assert "| Mustard bottle | Mean | 0.700 (0.657) |" in table.markdown()


def test_metrics_and_transfer_tables_count_runs() -> None:
    runs = [_optimization("w1 = 1", [0.1, 0.6], rep=0, weights=(1, 0, 0, 0), lifts=(1.0,)),
            _optimization("w1 = 1", [0.1, 0.2], rep=1, weights=(1, 0, 0, 0), lifts=(0.0,)),
            _optimization("w3 = 1", [0.4, 0.3], rep=0, weights=(0, 0, 1, 0), lifts=(0.0,))]
    data = CampaignData("c", {"preset": "metrics", "n_init": 1, "iterations": 1}, runs)
    table = metrics_table(data)
    assert table.rows[0][2] == cell("2.00", "12.52")  # only the run that got there
    assert table.rows[1][2] == cell("1/2", "0/10")
    assert table.rows[1][4] == cell("1/1", "5/10")
    assert transfer_successes(data) == {"iso": 1, "eps": 0, "vol": 0, "uni": 0}
    transfer = transfer_table(CampaignData("t", {"preset": "transfer"}, runs))
    assert transfer.rows[-1][2] == cell("1/2", "8/15")


@pytest.mark.parametrize(("objects", "named"), [
    (("chips_can", "ycb_mug"), "2 objects: Pringles (chips can), Mug"),
    (("lego_duplo",), "1 object: Lego (Duplo)"),
])
def test_the_heading_counts_the_objects_the_campaign_ran(objects, named) -> None:
    data = CampaignData("objects-3+2", {"preset": "objects"},
                        [_optimization("y_gr w2 = 1", [0.1, 0.2], obj=obj, rep=rep)
                         for obj in objects for rep in range(2)])
    heading = campaign_heading(data)
    assert heading == f"## Table II: objects-3+2 (y_gr with w2 = 1 on the arm; {named})"
