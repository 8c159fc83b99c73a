"""GP posterior and marginal likelihood against dense, independent computations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from gradient_checks import assert_posterior_gradients_match_differences
from scipy.stats import multivariate_normal

from graspbo.bo.gp import GaussianProcess, GPFitWarning
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.likelihood import MarginalLikelihood


def dense_matern52(a: np.ndarray, b: np.ndarray, ls: np.ndarray, sf2: float) -> np.ndarray:
    out = np.empty((len(a), len(b)))
    for i, xa in enumerate(a):
        for j, xb in enumerate(b):
            r = np.sqrt(np.sum(((xa - xb) / ls) ** 2))
            out[i, j] = sf2 * (1 + np.sqrt(5) * r + 5 * r**2 / 3) * np.exp(-np.sqrt(5) * r)
    return out


def dense_posterior(x, y, u, ls, sf2, noise):
    k = dense_matern52(x, x, ls, sf2) + noise * np.eye(len(x))
    ones = np.ones(len(x))
    m = (ones @ np.linalg.solve(k, y)) / (ones @ np.linalg.solve(k, ones))
    ks = dense_matern52(u, x, ls, sf2)
    mean = m + ks @ np.linalg.solve(k, y - m)
    var = sf2 - np.einsum("qn,nq->q", ks, np.linalg.solve(k, ks.T))
    return mean, var, m, k


@pytest.fixture
def data():
    rng = np.random.default_rng(3)
    x = rng.random((15, 3))
    y = np.sin(4 * x[:, 0]) + x[:, 1] ** 2 - x[:, 2]
    y = (y - y.mean()) / y.std()
    return x, y, rng.random((9, 3))


def thetas_for(prior: HyperPrior, rng: np.random.Generator, dim: int, m: int) -> np.ndarray:
    return prior.sample(dim, m, rng)


@pytest.mark.parametrize("learn_noise", [False, True])
def test_posterior_matches_dense_solve(data, learn_noise):
    x, y, u = data
    prior = HyperPrior(learn_noise=learn_noise, noise_loc=np.log(1e-2), noise_scale=0.5)
    thetas = thetas_for(prior, np.random.default_rng(0), 3, 4)
    gp = GaussianProcess(x, y, thetas, prior)
    post = gp.predict(u)
    post_g = gp.predict(u, gradient=True)
    for i, theta in enumerate(thetas):
        h = prior.unpack(theta)
        assert gp.jitters[i] == 0.0
        mean, var, m, _ = dense_posterior(x, y, u, h.lengthscales, h.signal_variance,
                                          h.noise_variance)
        assert gp.means[i] == pytest.approx(m, abs=1e-8)
        np.testing.assert_allclose(post.mean[i], mean, atol=1e-8)
        np.testing.assert_allclose(post.variance[i], var, atol=1e-8)
        np.testing.assert_allclose(post_g.mean[i], mean, atol=1e-8)
        np.testing.assert_allclose(post_g.variance[i], var, atol=1e-8)


def test_posterior_gradients_match_finite_differences(data):
    x, y, u = data
    prior = HyperPrior()
    gp = GaussianProcess(x, y, thetas_for(prior, np.random.default_rng(1), 3, 3), prior)
    assert_posterior_gradients_match_differences(gp, u)


def test_gradient_finite_at_a_data_point(data):
    x, y, _ = data
    prior = HyperPrior()
    gp = GaussianProcess(x, y, prior.default_theta(3), prior)
    post = gp.predict(x[:2], gradient=True)
    assert np.all(np.isfinite(post.mean_grad)) and np.all(np.isfinite(post.variance_grad))
    # interpolation: nearly the data, nearly zero variance (noise 1e-6)
    np.testing.assert_allclose(post.mean[0], y[:2], atol=1e-4)
    assert np.all(post.variance[0] < 1e-5)


@pytest.mark.parametrize("learn_noise", [False, True])
def test_marginal_likelihood_matches_gaussian_logpdf_and_fd(data, learn_noise):
    x, y, _ = data
    prior = HyperPrior(learn_noise=learn_noise, noise_loc=np.log(1e-2), noise_scale=0.5)
    lik = MarginalLikelihood(x, y, prior)
    for theta in thetas_for(prior, np.random.default_rng(2), 3, 3):
        h = prior.unpack(theta)
        _, _, m, k = dense_posterior(x, y, x[:1], h.lengthscales, h.signal_variance,
                                     h.noise_variance)
        expected = multivariate_normal(mean=np.full(len(y), m), cov=k).logpdf(y)
        value, grad = lik.value_and_grad(theta)
        assert value == pytest.approx(expected, abs=1e-8)
        assert lik.value(theta) == pytest.approx(expected, abs=1e-8)
        assert lik.profiled_mean(theta) == pytest.approx(m, abs=1e-8)
        eps = 1e-6
        fd = [(lik.value(theta + eps * e) - lik.value(theta - eps * e)) / (2 * eps)
              for e in np.eye(theta.size)]
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-5)


def test_batched_likelihood_matches_logpdf_row_by_row(data):
    """One batch holding factorizable rows, a non-finite covariance and a row outside the
    prior's bounds: each row gets the dense log density (or -inf), as if evaluated alone."""
    x, y, _ = data
    prior = HyperPrior()
    lik = MarginalLikelihood(x, y, prior)
    thetas = thetas_for(prior, np.random.default_rng(5), 3, 5)
    thetas[2] = [0.0, 0.0, 0.0, 800.0]  # signal variance overflows
    thetas[4] = prior.bounds(3)[:, 1] + 1.0
    expected = []
    for theta in thetas[[0, 1, 3]]:
        h = prior.unpack(theta)
        _, _, m, k = dense_posterior(x, y, x[:1], h.lengthscales, h.signal_variance,
                                     h.noise_variance)
        expected.append(multivariate_normal(mean=np.full(len(y), m), cov=k).logpdf(y))
    values = lik.values(thetas)
    np.testing.assert_allclose(values[[0, 1, 3]], expected, atol=1e-8)
    assert values[2] == -np.inf
    posteriors = lik.log_posteriors(thetas)
    z = (thetas[[0, 1, 3]] - prior.locs_scales(3)[0]) / prior.locs_scales(3)[1]
    np.testing.assert_allclose(posteriors[[0, 1, 3]],
                               np.array(expected) - 0.5 * (z * z).sum(axis=1), atol=1e-8)
    assert posteriors[2] == -np.inf and posteriors[4] == -np.inf


def test_profiled_mean_maximizes_likelihood(data):
    x, y, _ = data
    prior = HyperPrior()
    theta = prior.default_theta(3)
    h = prior.unpack(theta)
    _, _, m, k = dense_posterior(x, y, x[:1], h.lengthscales, h.signal_variance,
                                 h.noise_variance)
    best = MarginalLikelihood(x, y, prior).value(theta)
    for shift in (-0.1, 0.1):
        other = multivariate_normal(mean=np.full(len(y), m + shift), cov=k).logpdf(y)
        assert other < best


def test_duplicated_points_and_constant_y_fit():
    x = np.array([[0.2, 0.3], [0.2, 0.3], [0.2, 0.3], [0.7, 0.1]])
    prior = HyperPrior()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gp = GaussianProcess(x, np.zeros(4), prior.default_theta(2), prior)
    post = gp.predict(np.array([[0.5, 0.5]]), gradient=True)
    np.testing.assert_allclose(post.mean, 0.0, atol=1e-12)
    assert np.all(np.isfinite(post.variance_grad))
    gp = GaussianProcess(x, np.array([1.0, -1.0, 0.5, 0.0]), prior.default_theta(2), prior)
    assert np.isfinite(gp.predict(x).mean).all()


def test_unfactorizable_covariance_falls_back_with_warning():
    # an overflowing signal variance makes the covariance non-finite: no jitter can help
    x = np.random.default_rng(0).random((6, 2))
    prior = HyperPrior()
    theta = np.array([0.0, 0.0, 800.0])
    with pytest.warns(GPFitWarning):
        gp = GaussianProcess(x, np.linspace(-1, 1, 6), theta, prior)
    assert gp.hypers[0].signal_variance == pytest.approx(1.0)
    assert np.all(np.isfinite(gp.predict(x).mean))
