"""Known constraints and the prior score: a feasibility predicate the engine asks instead of
learning it, and a preference score that orders the points tried before the data say anything."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.bo import AcquisitionSearch, BayesianOptimizer, RandomSearch, SobolSearch, Space

FAST = AcquisitionSearch(n_candidates=256, n_polish=2, n_local=1, max_iter=30)
SPACE = Space.box([0.0, 0.0, 0.0], [2.0, 1.0, 1.0])
CENTRE = np.array([1.5, 0.3, 0.6])


class CountingPredicate:
    """Feasible: outside the slab x0 < 0.8 (40 % of the box); counts the points it is asked."""

    def __init__(self) -> None:
        self.asked: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.asked.extend(np.atleast_2d(x))
        return np.asarray(x)[:, 0] >= 0.8


def distance_score(x: np.ndarray) -> np.ndarray:
    """Distance to ``CENTRE`` beyond 0.3: promising within a ball of radius 0.3."""
    return np.linalg.norm(np.asarray(x) - CENTRE, axis=1) - 0.3


def objective(x: np.ndarray) -> float:
    return float(np.exp(-8.0 * np.sum((x - CENTRE) ** 2)))


@pytest.mark.parametrize("make", [
    lambda feasible: BayesianOptimizer(SPACE, n_init=6, seed=2, search=FAST,
                                       hyperparameters="map", feasible=feasible),
    lambda feasible: RandomSearch(SPACE, seed=2, feasible=feasible),
    lambda feasible: SobolSearch(SPACE, seed=2, feasible=feasible),
])
def test_every_proposal_is_feasible_and_each_point_is_checked_once(make) -> None:
    predicate = CountingPredicate()
    optimizer = make(predicate)
    for _ in range(14):
        x = optimizer.ask()
        assert x[0] >= 0.8
        optimizer.tell(x, objective(x))
    asked = np.array(predicate.asked)
    assert len(np.unique(asked, axis=0)) == len(asked)


def test_the_design_takes_promising_feasible_points_first_and_still_spreads() -> None:
    optimizer = BayesianOptimizer(SPACE, n_init=8, seed=4, feasible=CountingPredicate(),
                                  preference=distance_score)
    design = SPACE.from_unit(optimizer.design())
    assert np.all(design[:, 0] >= 0.8)
    assert np.all(distance_score(design) <= 0.0)
    # stream order inside the ball, not the 8 points nearest its centre: they spread over it
    nearest = np.sort(distance_score(SPACE.from_unit(np.random.default_rng(0).random((4096, 3)))))
    assert np.mean(distance_score(design)) > nearest[:8].mean() + 0.05
    spread = np.linalg.norm(design[:, None] - design[None], axis=2)[~np.eye(8, dtype=bool)]
    assert spread.min() > 0.02


def test_after_a_flat_design_the_asks_go_in_ascending_score() -> None:
    optimizer = BayesianOptimizer(SPACE, n_init=8, seed=4, feasible=CountingPredicate(),
                                  preference=distance_score)
    for _ in range(14):
        x = optimizer.ask()
        optimizer.tell(x, 0.0)  # nothing touched: every value is the same
    later = optimizer.observations[0][8:]
    scores = distance_score(later)
    assert np.all(np.diff(scores) >= 0.0)
    assert np.all(later[:, 0] >= 0.8)
    # the first of them is about the best of a 4,096-point stream: below the 1 % quantile of
    # feasible uniform points' scores
    uniform = SPACE.from_unit(np.random.default_rng(1).random((20_000, 3)))
    feasible_scores = distance_score(uniform[uniform[:, 0] >= 0.8])
    assert scores[0] < np.quantile(feasible_scores, 0.01)
    assert len(np.unique(later, axis=0)) == len(later)


def test_without_a_preference_the_flat_continuation_ignores_any_score() -> None:
    plain = BayesianOptimizer(SPACE, n_init=8, seed=4, feasible=CountingPredicate())
    for _ in range(14):
        plain.tell(plain.ask(), 0.0)
    scores = distance_score(plain.observations[0][8:])
    assert np.any(np.diff(scores) < 0.0)


def test_a_score_of_the_wrong_shape_is_refused() -> None:
    optimizer = BayesianOptimizer(SPACE, n_init=4, seed=0,
                                  preference=lambda x: np.zeros(len(x) + 1))
    with pytest.raises(ValueError, match="preference score must return"):
        optimizer.ask()
