"""The proposals' spacing: a run-time distance the model's proposals keep from the data."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.bo import AcquisitionSearch, BayesianOptimizer, Space
from graspbo.bo.acq_optimizer import is_duplicate

FAST = AcquisitionSearch(n_candidates=256, n_polish=2, n_local=2, max_iter=30)
SPACE = Space.box([0.0, 0.0], [1.0, 1.0])
PEAK = np.array([0.62, 0.41])


def peak(x: np.ndarray) -> float:
    """A narrow bump: EI is largest right next to the best point once one is near the peak."""
    return float(np.exp(-np.sum((x - PEAK) ** 2) / 0.02))


def optimizer_with_data(spacing: float, feasible=None) -> BayesianOptimizer:
    optimizer = BayesianOptimizer(SPACE, n_init=8, seed=5, search=FAST, hyperparameters="map",
                                  feasible=feasible)
    x = np.vstack([optimizer.design(), PEAK + 0.01])
    optimizer.tell(x, [peak(p) for p in x])
    optimizer.spacing = spacing
    return optimizer


def gaps(optimizer: BayesianOptimizer, asks: int) -> list[float]:
    """Max-norm distance of each of ``asks`` proposals to the points told before it."""
    out = []
    for _ in range(asks):
        u = optimizer.ask()
        x, _ = optimizer.observations
        out.append(float(np.abs(x - u).max(axis=1).min()))
        optimizer.tell(u, peak(u))
    return out


@pytest.mark.parametrize("feasible", [None, lambda x: np.ones(len(x), dtype=bool)])
def test_proposals_keep_the_spacing_from_every_told_point(feasible) -> None:
    assert min(gaps(optimizer_with_data(0.1, feasible), 6)) > 0.1


def test_without_spacing_the_same_search_proposes_next_to_the_best_point() -> None:
    # the property above is not vacuous: unconstrained, EI refines the peak's neighbourhood
    assert min(gaps(optimizer_with_data(0.0), 6)) < 0.05


def test_the_spacing_changes_between_asks_and_leaves_the_settings_alone() -> None:
    optimizer = optimizer_with_data(0.1)
    first = gaps(optimizer, 2)
    optimizer.spacing = 0.0
    assert min(first) > 0.1
    assert optimizer.spacing == 0.0
    assert "spacing" not in optimizer.state_dict()["settings"]


@pytest.mark.parametrize("value", [-0.01, 1.0, float("nan"), float("inf")])
def test_a_spacing_outside_the_cube_is_refused(value: float) -> None:
    optimizer = BayesianOptimizer(SPACE, seed=0)
    with pytest.raises(ValueError, match="spacing"):
        optimizer.spacing = value


def test_is_duplicate_tolerance_is_a_max_norm_radius() -> None:
    observed = np.array([[0.5, 0.5]])
    u = np.array([[0.55, 0.5], [0.55, 0.56], [0.5, 0.5 + 1e-12]])
    assert is_duplicate(u, observed).tolist() == [False, False, True]
    assert is_duplicate(u, observed, 0.055).tolist() == [True, False, True]
