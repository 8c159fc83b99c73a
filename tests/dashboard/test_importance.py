"""The parameters' variance shares of a GP of the trials, against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.dashboard.importance import variance_shares


def _points(n: int, d: int, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).random((n, d))


def test_a_function_of_one_parameter_gives_it_all_the_variance() -> None:
    x = _points(60, 3)
    shares = variance_shares(x, np.sin(2 * np.pi * x[:, 0]), ("a", "b", "c"))
    assert shares.shares[0] > 0.97
    assert max(shares.shares[1:]) < 0.01 and shares.interactions < 0.03
    assert shares.n_trials == 60


def test_an_additive_function_splits_the_variance_by_its_terms() -> None:
    # y = 2 x1 + x2 on the unit square: Var = (4 + 1) / 12, shares 4/5 and 1/5
    x = _points(80, 3)
    shares = variance_shares(x, 2 * x[:, 0] + x[:, 1], ("a", "b", "c"))
    np.testing.assert_allclose(shares.shares, [0.8, 0.2, 0.0], atol=0.02)
    assert shares.interactions < 0.02


def test_a_product_leaves_its_interaction_to_no_parameter() -> None:
    # y = x1 x2: Var = 7/144, each main effect 3/144, the interaction 1/144
    x = _points(80, 2)
    shares = variance_shares(x, x[:, 0] * x[:, 1], ("a", "b"))
    np.testing.assert_allclose(shares.shares, [3 / 7, 3 / 7], atol=0.04)
    assert shares.interactions == pytest.approx(1 / 7, abs=0.04)


def test_constant_outcomes_have_nothing_to_explain_and_one_trial_is_refused() -> None:
    x = _points(5, 2)
    shares = variance_shares(x, np.full(5, 0.3), ("a", "b"))
    assert shares.shares == (0.0, 0.0) and shares.interactions == 0.0
    assert shares.as_dict()["parameters"] == [{"name": "a", "share": 0.0},
                                             {"name": "b", "share": 0.0}]
    with pytest.raises(ValueError, match="at least two trials"):
        variance_shares(x[:1], np.zeros(1), ("a", "b"))
