"""Asks with pending points: the proposal that would follow them in one batch."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.bo import BayesianOptimizer, RandomSearch, SobolSearch
from graspbo.bo.testfunctions import BRANIN


def told(optimizer, n: int):
    rng = np.random.default_rng(3)
    x = BRANIN.space.from_unit(rng.random((n, 2)))
    optimizer.tell(x, np.array([BRANIN(p) for p in x]))
    return optimizer


@pytest.mark.parametrize("n_told", [2, 9])  # in the design / after it
@pytest.mark.parametrize("kind", ["bo", "random", "sobol"])
def test_an_ask_after_pending_points_is_the_next_row_of_one_batch(kind, n_told):
    def make():
        if kind == "bo":
            return told(BayesianOptimizer(BRANIN.space, n_init=5, seed=1, n_samples=3,
                                          hyperparameters="map"), n_told)
        cls = RandomSearch if kind == "random" else SobolSearch
        return told(cls(BRANIN.space, seed=1), n_told)

    batch = make().ask(batch=3)
    optimizer = make()
    following = optimizer.ask(pending=batch[:2])
    np.testing.assert_allclose(following, batch[2], atol=1e-12)
    np.testing.assert_allclose(optimizer.ask(pending=batch[:1]), batch[1], atol=1e-12)
    assert optimizer.phase_after(2) == ("init" if kind != "bo" or n_told + 2 < 5 else "bo")


def test_the_model_keeps_away_from_pending_points_and_learns_from_told_ones_only():
    optimizer = told(BayesianOptimizer(BRANIN.space, n_init=5, seed=0), 12)
    alone = optimizer.ask()
    learned = optimizer.hyperparameter_samples
    after = optimizer.ask(pending=alone[None, :])
    np.testing.assert_array_equal(optimizer.hyperparameter_samples, learned)
    gap = np.abs(BRANIN.space.to_unit(after) - BRANIN.space.to_unit(alone)).max()
    assert gap > 1e-3
    assert optimizer.n_observations == 12


def test_pending_points_of_the_wrong_shape_are_refused():
    optimizer = told(RandomSearch(BRANIN.space, seed=0), 3)
    with pytest.raises(ValueError, match="pending"):
        optimizer.ask(pending=np.zeros((2, 3)))
