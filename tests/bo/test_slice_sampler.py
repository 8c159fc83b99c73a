"""Slice sampler on known densities; hyperparameter learners on data with known structure."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.learners import PointEstimateLearner, SliceSamplingLearner, make_learner
from graspbo.bo.likelihood import MarginalLikelihood
from graspbo.bo.slice_sampler import slice_sample, slice_sweep


def test_correlated_gaussian_mean_and_covariance():
    mean = np.array([1.0, -2.0])
    cov = np.array([[1.0, 0.8], [0.8, 2.0]])
    prec = np.linalg.inv(cov)

    def log_density(x):
        d = x - mean
        return -0.5 * np.einsum("ci,ij,cj->c", d, prec, d)

    draws = slice_sample(log_density, np.zeros(2), 6000, np.random.default_rng(0), burn_in=100)
    np.testing.assert_allclose(draws.mean(axis=0), mean, atol=0.1)
    np.testing.assert_allclose(np.cov(draws.T), cov, rtol=0.1, atol=0.05)


def test_bounded_support_gamma_mean_and_variance():
    # Gamma(shape 3, scale 1) on [0, inf): mean 3, variance 3
    def log_density(x):
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(x[:, 0] <= 0, -np.inf, 2 * np.log(x[:, 0]) - x[:, 0])

    draws = slice_sample(log_density, np.array([1.0]), 8000, np.random.default_rng(1),
                         widths=2.0, lower=0.0, upper=np.inf, burn_in=50)
    assert draws.min() > 0
    assert draws.mean() == pytest.approx(3.0, abs=0.12)
    assert draws.var() == pytest.approx(3.0, rel=0.1)


def test_ensemble_in_lockstep_reaches_the_target_from_a_bad_start():
    """4,000 chains started at one far point, advanced together: after a few sweeps their
    states are draws of a bounded, skewed 2-d target (independent Gamma(2) x Beta(2, 5))."""
    def log_density(x):
        with np.errstate(divide="ignore", invalid="ignore"):
            inside = (x[:, 0] > 0) & (x[:, 1] > 0) & (x[:, 1] < 1)
            value = np.log(x[:, 0]) - x[:, 0] + np.log(x[:, 1]) + 4 * np.log1p(-x[:, 1])
        return np.where(inside, value, -np.inf)

    rng = np.random.default_rng(4)
    x = np.tile([9.0, 0.9], (4000, 1))
    log_p = log_density(x)
    for _ in range(30):
        x, log_p = slice_sweep(log_density, x, log_p, rng, widths=np.array([1.0, 0.3]),
                               lower=np.array([0.0, 0.0]), upper=np.array([np.inf, 1.0]))
    np.testing.assert_allclose(log_p, log_density(x))
    assert x[:, 0].mean() == pytest.approx(2.0, abs=0.08)
    assert x[:, 0].var() == pytest.approx(2.0, rel=0.1)
    assert x[:, 1].mean() == pytest.approx(2 / 7, abs=0.01)
    assert x[:, 1].var() == pytest.approx(10 / (49 * 8), rel=0.1)
    assert abs(np.corrcoef(x.T)[0, 1]) < 0.05


def test_start_outside_support_is_rejected():
    with pytest.raises(ValueError, match="positive density"):
        slice_sample(lambda x: np.full(len(x), -np.inf), np.zeros(1), 5, np.random.default_rng(0))


@pytest.fixture
def one_relevant_dimension():
    rng = np.random.default_rng(7)
    x = rng.random((30, 2))
    y = np.sin(6 * x[:, 0])  # x1 irrelevant
    return MarginalLikelihood(x, (y - y.mean()) / y.std(), HyperPrior())


def test_point_estimates_are_stationary_and_find_the_relevant_dimension(one_relevant_dimension):
    lik = one_relevant_dimension
    prior = lik.prior
    bounds = prior.bounds(2)
    for learner in (make_learner("ml2"), make_learner("map")):
        theta = learner.learn(lik, np.random.default_rng(0))[0]
        assert theta[0] < theta[1]  # shorter lengthscale on the relevant input
        _, grad = lik.value_and_grad(theta)
        if learner.use_prior:
            grad = grad + prior.grad_log_density(theta)
        interior = (theta > bounds[:, 0] + 1e-6) & (theta < bounds[:, 1] - 1e-6)
        np.testing.assert_allclose(grad[interior], 0.0, atol=1e-3)
        # better than every one of 200 prior draws under its own criterion
        draws = prior.sample(2, 200, np.random.default_rng(1))
        crit = (lik.log_posterior if learner.use_prior else lik.value)
        assert crit(theta) >= max(crit(t) for t in draws)


def test_mcmc_samples_concentrate_and_warm_start(one_relevant_dimension):
    lik = one_relevant_dimension
    learner = SliceSamplingLearner(n_samples=8)
    cold = learner.learn(lik, np.random.default_rng(0))
    assert cold.shape == (8, 3)
    assert len(np.unique(cold[:, 0])) == 8  # chains diverged from their common start
    assert np.all(cold[:, 0] < cold[:, 1])
    bounds = lik.prior.bounds(2)
    assert np.all(cold >= bounds[:, 0]) and np.all(cold <= bounds[:, 1])
    warm = learner.learn(lik, np.random.default_rng(1), previous=cold)
    assert warm.shape == cold.shape and np.all(np.isfinite([lik.log_posterior(t) for t in warm]))


def test_mcmc_sample_mean_tracks_long_chain(one_relevant_dimension):
    """The cheap ensemble (10 chains, MAP start, 10 sweeps) against one long chain."""
    lik = one_relevant_dimension
    long_chain = slice_sample(lik.log_posteriors, lik.prior.default_theta(2), 600,
                              np.random.default_rng(2), lower=lik.prior.bounds(2)[:, 0],
                              upper=lik.prior.bounds(2)[:, 1], burn_in=50)
    ensemble = np.vstack([SliceSamplingLearner().learn(lik, np.random.default_rng(s))
                          for s in range(3)])
    spread = long_chain.std(axis=0)
    assert np.all(np.abs(ensemble.mean(axis=0) - long_chain.mean(axis=0)) < 0.6 * spread + 0.05)


def test_bad_learner_settings():
    with pytest.raises(ValueError):
        make_learner("nuts")
    with pytest.raises(ValueError):
        SliceSamplingLearner(n_samples=0)
    with pytest.raises(ValueError):
        PointEstimateLearner(use_prior=True, n_starts=0)
