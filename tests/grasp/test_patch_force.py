"""The taxel-to-contact rule, against a taxel-by-taxel computation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspbo.grasp.taxels import patch_force


def _by_hand(readings: np.ndarray, centers: np.ndarray, threshold: float):
    """Centroid, normal force and resultant summed over the active taxels one by one."""
    active = [(r, c) for r in range(readings.shape[0]) for c in range(readings.shape[1])
              if readings[r, c, 2] >= threshold and readings[r, c, 2] > 0.0]
    force = math.fsum(readings[r, c, 2] for r, c in active)
    if not active or force <= 0.0:
        return None
    centroid = [math.fsum(readings[r, c, 2] * centers[r, c, k] for r, c in active) / force
                for k in range(3)]
    resultant = [math.fsum(readings[r, c, k] for r, c in active) for k in range(3)]
    return np.array(centroid), force, np.array(resultant)


@settings(max_examples=200)
@given(st.integers(1, 6), st.integers(1, 6), st.floats(0.0, 0.5), st.integers(0, 2**32 - 1))
def test_patch_force_matches_a_taxel_by_taxel_sum(rows, cols, threshold, seed) -> None:
    rng = np.random.default_rng(seed)
    readings = rng.normal(0.0, 0.5, (rows, cols, 3))
    readings[rng.random((rows, cols)) < 0.3] = 0.0  # untouched taxels
    centers = rng.normal(0.0, 0.01, (rows, cols, 3))
    expected = _by_hand(readings, centers, threshold)
    measured = patch_force(readings, centers, threshold)
    if expected is None:
        assert measured is None
        return
    centroid, force, resultant = expected
    assert measured is not None
    assert measured.force == pytest.approx(force, rel=1e-12)
    np.testing.assert_allclose(measured.centroid, centroid, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(measured.resultant, resultant, rtol=1e-12, atol=1e-12)


def test_inactive_taxels_count_for_nothing_and_the_threshold_is_inclusive() -> None:
    centers = np.arange(2 * 2 * 3, dtype=float).reshape(2, 2, 3)
    readings = np.zeros((2, 2, 3))
    readings[0, 0] = [5.0, 5.0, 0.049]  # below the threshold
    readings[0, 1] = [1.0, 1.0, -2.0]  # pulling
    readings[1, 0] = [3.0, 0.0, 0.0]  # shear without pressure
    assert patch_force(readings, centers, 0.05) is None
    assert patch_force(readings[1:, :1], centers[1:, :1], 0.0) is None  # a zero reading is no load
    readings[1, 1] = [0.2, -0.1, 0.05]
    measured = patch_force(readings, centers, 0.05)
    assert measured is not None
    assert measured.force == 0.05
    np.testing.assert_array_equal(measured.centroid, centers[1, 1])
    np.testing.assert_array_equal(measured.resultant, [0.2, -0.1, 0.05])
