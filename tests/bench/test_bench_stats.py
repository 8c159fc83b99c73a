"""Statistics and bookkeeping of the grasp benchmark, checked against scipy and by hand."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from grasp_peers.problems import PROBLEM_CODE, code_hash
from grasp_peers.runner import RunCache, RunResult
from grasp_peers.stats import curve_band, difference_interval, mean_interval


def test_mean_interval_matches_scipy():
    sample = np.random.default_rng(0).normal(2.0, 0.5, size=10)
    interval = mean_interval(sample)
    low, high = stats.t.interval(0.95, sample.size - 1, loc=sample.mean(),
                                 scale=stats.sem(sample))
    assert interval.mean == pytest.approx(sample.mean())
    assert (interval.low, interval.high) == pytest.approx((low, high))


def test_curve_band_is_the_columnwise_interval():
    curves = np.maximum.accumulate(np.random.default_rng(1).random((10, 7)), axis=1)
    mean, low, high = curve_band(curves)
    for j in range(curves.shape[1]):
        column = mean_interval(curves[:, j])
        assert (mean[j], low[j], high[j]) == pytest.approx((column.mean, column.low,
                                                            column.high))


def test_difference_interval_matches_welch():
    rng = np.random.default_rng(2)
    a, b = rng.normal(1.0, 0.2, 10), rng.normal(0.8, 0.6, 10)
    interval = difference_interval(a, b)
    reference = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert (interval.low, interval.high) == pytest.approx((reference.low, reference.high))


def test_constant_samples_give_point_intervals():
    assert mean_interval([0.0] * 5).half_width == 0.0
    assert difference_interval([1.0] * 3, [1.0] * 3).mean == 0.0


def make_run(y, seed=0):
    n = len(y)
    return RunResult("random", "mug", seed, list(y), [0.1] * n, [0.01] * n, 1.0, 0.002)


def test_first_above_and_seconds_until():
    run = make_run([0.0, 0.2, 0.6, 0.1, 0.9])
    assert run.first_above(0.5) == 3
    assert run.first_above(0.95) is None
    assert run.seconds_until(3) == pytest.approx(3 * 0.11)
    np.testing.assert_array_equal(run.best_so_far, [0.0, 0.2, 0.6, 0.6, 0.9])


def test_run_cache_round_trip(tmp_path):
    cache = RunCache(tmp_path, "key")
    assert cache.load("random", "mug", 3) is None
    run = make_run([0.1, 0.4], seed=3)
    cache.save(run)
    loaded = cache.load("random", "mug", 3)
    assert loaded.cached and loaded.y == run.y and loaded.wall == run.wall


def test_code_hash_follows_the_sources(tmp_path):
    (tmp_path / "pkg").mkdir()
    source = tmp_path / "pkg" / "a.py"
    source.write_text("x = 1\n")
    before = code_hash(("pkg",), tmp_path)
    assert code_hash(("pkg",), tmp_path) == before
    source.write_text("x = 2\n")
    assert code_hash(("pkg",), tmp_path) != before


def test_code_hash_follows_the_robot_descriptions_and_the_engines(tmp_path):
    """A robot description (``.toml``) is part of the problem; the MuJoCo engine's code too."""
    (tmp_path / "pkg").mkdir()
    description = tmp_path / "pkg" / "hand.toml"
    description.write_text("stiffness = 1.0\n")
    before = code_hash(("pkg",), tmp_path)
    description.write_text("stiffness = 2.0\n")
    changed = code_hash(("pkg",), tmp_path)
    assert changed != before
    (tmp_path / "pkg" / "notes.txt").write_text("not code\n")
    assert code_hash(("pkg",), tmp_path) == changed
    assert {"engines", "world", "robots"} <= set(PROBLEM_CODE)
