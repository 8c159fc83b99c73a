"""Log-EI and UCB: closed forms, far tail, gradients."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import norm

from graspbo.bo.acquisition import (
    LogExpectedImprovement,
    UpperConfidenceBound,
    log_h,
    log_h_derivative,
)
from graspbo.bo.gp import GaussianProcess
from graspbo.bo.hyperparameters import HyperPrior

FAR = np.array([-30.0, -1e3, -1e6])


def test_log_h_matches_closed_form_where_it_is_accurate():
    z = np.linspace(-5, 6, 221)
    direct = norm.pdf(z) + z * norm.cdf(z)
    np.testing.assert_allclose(np.exp(log_h(z)), direct, rtol=1e-8)


def test_log_h_far_tail_is_finite_monotone_and_asymptotic():
    z = -np.logspace(-3, 8, 2000)[::-1]  # -1e8 .. -1e-3, increasing
    z = np.concatenate([z, np.linspace(0, 30, 50)])
    v = log_h(z)
    assert np.all(np.isfinite(v))
    assert np.all(np.diff(v) > 0)
    # h(z) ~ φ(z)/z² (1 - 3/z²) as z -> -inf; bound the remainder independently of the code
    x = -FAR
    expected = norm.logpdf(-x) - 2 * np.log(x) + np.log1p(-3 / x**2)
    np.testing.assert_allclose(log_h(FAR), expected, rtol=1e-12, atol=20 / x[0] ** 4)
    # Mills-ratio bounds x/(x²+1) < R(x) < 1/x give 0 < h/φ < 1/(x²+1)
    xs = np.array([1.5, 3.0, 10.0, 50.0, 99.0, 101.0, 1e4])
    rel = log_h(-xs) - norm.logpdf(xs)
    assert np.all(rel < -np.log1p(xs**2))


def test_log_h_continuous_at_branch_points():
    for zb in (-1.0, -100.0):
        lo, hi = log_h(np.array([zb - 1e-9])), log_h(np.array([zb + 1e-9]))
        assert abs(hi - lo)[0] < 1e-6 * max(1.0, abs(zb))
        dlo, dhi = log_h_derivative(np.array([zb - 1e-9])), log_h_derivative(np.array([zb]))
        assert abs(dhi - dlo)[0] < 1e-6 * abs(dlo[0])


@pytest.mark.parametrize("z0", [*FAR.tolist(), -50.0, -2.0, -0.3, 0.0, 2.5])
def test_log_h_derivative_matches_finite_differences(z0):
    h = 1e-6 * max(1.0, abs(z0))
    fd = (log_h(np.array([z0 + h])) - log_h(np.array([z0 - h]))) / (2 * h)
    d = log_h_derivative(np.array([z0]))
    assert np.isfinite(d[0]) and d[0] > 0
    assert d[0] == pytest.approx(fd[0], rel=1e-5)


@pytest.fixture
def gp():
    rng = np.random.default_rng(5)
    x = rng.random((12, 2))
    y = np.cos(3 * x[:, 0]) * x[:, 1]
    y = (y - y.mean()) / y.std()
    prior = HyperPrior()
    return GaussianProcess(x, y, prior.sample(2, 4, rng), prior), y


def test_ei_equals_closed_form_and_monte_carlo(gp):
    model, y = gp
    u = np.random.default_rng(1).random((6, 2))
    best = float(y.max())
    value = LogExpectedImprovement(model, best)(u)
    post = model.predict(u)
    sd = np.sqrt(post.variance)
    z = (post.mean - best) / sd
    closed = np.mean((post.mean - best) * norm.cdf(z) + sd * norm.pdf(z), axis=0)
    np.testing.assert_allclose(np.exp(value), closed, rtol=1e-9)
    draws = post.mean[:, :, None] + sd[:, :, None] * np.random.default_rng(2).standard_normal(
        (1, 1, 200_000))
    mc = np.maximum(draws - best, 0).mean(axis=(0, 2))
    np.testing.assert_allclose(np.exp(value), mc, rtol=0.03, atol=1e-4)


@pytest.mark.parametrize("offset", [0.0, 30.0, 1e3, 1e6])
def test_acquisition_gradients_match_finite_differences(gp, offset):
    model, y = gp
    u = np.random.default_rng(3).random((5, 2)) * 0.9 + 0.05
    # an incumbent far above the model puts z deep in the tail (z ~ -offset)
    best = float(y.max()) + offset * np.sqrt(model.predict(u).variance.max())
    for acq in (LogExpectedImprovement(model, best), UpperConfidenceBound(model, 1.5)):
        value, grad = acq.value_and_grad(u)
        np.testing.assert_allclose(value, acq(u), rtol=1e-10, atol=1e-10)
        assert np.all(np.isfinite(value)) and np.all(np.isfinite(grad))
        h = 1e-6
        for k in range(2):
            step = np.zeros(2)
            step[k] = h
            fd = (acq(u + step) - acq(u - step)) / (2 * h)
            np.testing.assert_allclose(grad[:, k], fd, rtol=2e-4,
                                       atol=1e-6 * max(1.0, np.abs(value).max()))


def test_log_ei_far_below_incumbent_stays_finite_and_ordered(gp):
    model, y = gp
    u = np.random.default_rng(4).random((50, 2))
    values = [LogExpectedImprovement(model, float(y.max()) + b)(u) for b in (0.0, 10.0, 1e3)]
    assert all(np.all(np.isfinite(v)) for v in values)
    assert np.all(values[0] > values[1]) and np.all(values[1] > values[2])


def test_ucb_matches_mean_plus_beta_std(gp):
    model, _ = gp
    u = np.random.default_rng(6).random((7, 2))
    post = model.predict(u)
    expected = np.mean(post.mean + 2.0 * np.sqrt(post.variance), axis=0)
    np.testing.assert_allclose(UpperConfidenceBound(model, 2.0)(u), expected, rtol=1e-12)
