"""Intervals of differences against independent computations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from graspbo.experiments.intervals import Interval, mean_difference, proportion_difference


def test_welch_interval_matches_scipy() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.normal(0.6, 0.2, 10), rng.normal(0.4, 0.05, 7)
    ours = mean_difference(a, b)
    theirs = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert ours.estimate == pytest.approx(a.mean() - b.mean())
    assert (ours.low, ours.high) == pytest.approx((theirs.low, theirs.high), rel=1e-10)


def test_newcombe_interval_matches_the_published_example() -> None:
    # Newcombe (1998), Statistics in Medicine 17:873, Table II, example (a): 56/70 vs 48/80,
    # method 10 (hybrid score): 0.0524 to 0.3339.
    interval = proportion_difference(56, 70, 48, 80)
    assert interval.estimate == pytest.approx(0.2)
    assert interval.low == pytest.approx(0.0524, abs=5e-4)
    assert interval.high == pytest.approx(0.3339, abs=5e-4)


@pytest.mark.parametrize(("low", "high", "verdict"),
                         [(0.1, 0.3, True), (-0.3, -0.1, False), (-0.1, 0.2, None)])
def test_verdict_follows_the_sign_of_the_whole_interval(low, high, verdict) -> None:
    assert Interval((low + high) / 2, low, high).verdict() is verdict


def test_bad_samples_are_refused() -> None:
    with pytest.raises(ValueError, match="two values"):
        mean_difference([1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="0 <= k <= n"):
        proportion_difference(3, 2, 1, 2)
