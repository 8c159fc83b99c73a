"""Unscented transform, unscented EI and the unscented incumbent."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspbo.bo import BayesianOptimizer, Space
from graspbo.bo.acquisition import LogExpectedImprovement, UnscentedExpectedImprovement
from graspbo.bo.gp import GaussianProcess
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.unscented import UnscentedTransform

SD = np.array([0.05, 0.02, 0.0])


@pytest.mark.parametrize("kappa", [0.5, 1.0, 3.0])
def test_sigma_points_reproduce_mean_and_covariance_away_from_edges(kappa):
    transform = UnscentedTransform(SD, kappa)
    assert transform.n_points == 7
    assert transform.weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert transform.weights[0] == pytest.approx(kappa / (3 + kappa))
    u = np.array([[0.5, 0.4, 0.6], [0.3, 0.7, 0.2]])
    points, free = transform.sigma_points(u)
    assert points.shape == (7, 2, 3) and free.all()
    mean = np.einsum("s,sqd->qd", transform.weights, points)
    np.testing.assert_allclose(mean, u, atol=1e-15)
    centred = points - u[None]
    cov = np.einsum("s,sqd,sqe->qde", transform.weights, centred, centred)
    for c in cov:
        np.testing.assert_allclose(c, np.diag(SD**2), atol=1e-15)


def test_sigma_points_are_clipped_to_the_box():
    points, free = UnscentedTransform(SD).sigma_points(np.array([[0.01, 0.5, 0.5]]))
    assert points.min() >= 0.0 and points.max() <= 1.0
    assert not free[:, 0, 0].all() and free[:, 0, 1:].all()


def test_invalid_noise_is_rejected():
    with pytest.raises(ValueError):
        UnscentedTransform([-0.1])
    with pytest.raises(ValueError):
        UnscentedTransform([0.1], kappa=0.0)
    with pytest.raises(ValueError):
        BayesianOptimizer(Space.box([0, 0], [1, 1]), input_noise=(0.1,))
    with pytest.raises(ValueError):
        BayesianOptimizer(Space.box([0], [1]), input_noise=(0.1,), acquisition="ucb")


@pytest.fixture
def gp():
    rng = np.random.default_rng(5)
    x = rng.random((12, 3))
    y = np.cos(3 * x[:, 0]) * x[:, 1] + x[:, 2]
    y = (y - y.mean()) / y.std()
    prior = HyperPrior()
    return GaussianProcess(x, y, prior.sample(3, 4, rng), prior), y


def test_unscented_ei_without_noise_equals_ei(gp):
    model, y = gp
    u = np.random.default_rng(1).random((6, 3))
    ei = LogExpectedImprovement(model, float(y.max()))
    uei = UnscentedExpectedImprovement(model, float(y.max()), UnscentedTransform(np.zeros(3)))
    np.testing.assert_allclose(uei(u), ei(u), rtol=1e-12, atol=1e-12)
    for a, b in zip(uei.value_and_grad(u), ei.value_and_grad(u), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("offset", [0.0, 30.0])
def test_unscented_ei_gradient_matches_finite_differences(gp, offset):
    model, y = gp
    rng = np.random.default_rng(3)
    # interior points and points whose sigma points are clipped at an edge
    u = np.vstack([rng.random((4, 3)) * 0.6 + 0.2, [[0.03, 0.5, 0.97], [0.5, 0.99, 0.02]]])
    best = float(y.max()) + offset * np.sqrt(model.predict(u).variance.max())
    acq = UnscentedExpectedImprovement(model, best, UnscentedTransform([0.08, 0.05, 0.1]))
    value, grad = acq.value_and_grad(u)
    np.testing.assert_allclose(value, acq(u), rtol=1e-10, atol=1e-10)
    assert np.all(np.isfinite(grad))
    h = 1e-6
    for k in range(3):
        step = np.zeros(3)
        step[k] = h
        fd = (acq(u + step) - acq(u - step)) / (2 * h)
        np.testing.assert_allclose(grad[:, k], fd, rtol=2e-4,
                                   atol=1e-6 * max(1.0, np.abs(value).max()))


def test_screen_keeps_the_unscented_values_of_its_best_candidates(gp):
    model, y = gp
    acq = UnscentedExpectedImprovement(model, float(y.max()), UnscentedTransform(SD))
    candidates = np.random.default_rng(8).random((70, 3))
    values = acq.screened(candidates)
    kept = np.isfinite(values)
    assert kept.sum() == 70 // 7
    np.testing.assert_allclose(values[kept], acq(candidates[kept]), rtol=1e-12)


def _peaks(x):
    x = float(np.asarray(x).reshape(-1)[0])
    return np.exp(-(((x - 0.2) / 0.01) ** 2)) + 0.8 * np.exp(-(((x - 0.7) / 0.1) ** 2))


def test_robust_best_without_noise_is_the_point_of_best_posterior_mean():
    opt = BayesianOptimizer(Space.box([0.0], [2.0]), seed=1, n_init=6, hyperparameters="map")
    x = np.linspace(0.0, 2.0, 9)[:, None]
    opt.tell(x, [_peaks(v / 2) for v in x])
    x_r, y_r, expected = opt.robust_best()
    gp = GaussianProcess(opt._u, opt._standardized(opt._y), opt.hyperparameter_samples,
                         opt.settings.prior)
    i = int(np.argmax(gp.predict(opt._u).mean.mean(axis=0)))
    np.testing.assert_array_equal(x_r, x[i])
    assert y_r == _peaks(x[i] / 2)
    assert expected == pytest.approx(y_r, abs=0.05)


def test_unscented_run_answers_the_wide_peak_and_round_trips():
    opt = BayesianOptimizer(Space.box([0.0], [1.0]), seed=0, n_init=8, input_noise=[0.05],
                            n_samples=5)
    for _ in range(20):
        x = opt.ask()
        opt.tell(x, _peaks(x))
    x_r, _, expected = opt.robust_best()
    assert abs(x_r[0] - 0.7) < 0.05
    # the expected value under the noise is below the peak value (E f ~ 0.65 there)
    assert 0.55 < expected < 0.75
    state = json.loads(json.dumps(opt.state_dict()))
    restored = BayesianOptimizer.from_state(state)
    assert restored.settings.input_noise == (0.05,)
    np.testing.assert_array_equal(restored.ask(), opt.ask())
