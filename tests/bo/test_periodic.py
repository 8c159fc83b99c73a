"""Periodic coordinates (circles): the kernel, GP, likelihood, acquisition search and optimizer.

The reference is independent of the chord formula: a plain GP (and a dense Gaussian log density)
on the points mapped onto the circle, ``u -> (cos 2 pi u, sin 2 pi u) / 2 pi``, with the
circle's two coordinates sharing one lengthscale.
"""

from __future__ import annotations

import numpy as np
import pytest
from gradient_checks import assert_posterior_gradients_match_differences
from scipy.stats import multivariate_normal

from graspbo.bo import BayesianOptimizer
from graspbo.bo.acq_optimizer import into_cube, is_duplicate, max_norm_gaps
from graspbo.bo.gp import GaussianProcess
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.likelihood import MarginalLikelihood
from graspbo.bo.settings import BOSettings
from graspbo.bo.space import Space
from graspbo.bo.unscented import UnscentedTransform

PERIODIC = np.array([False, True, False])


def on_circle(u: np.ndarray) -> np.ndarray:
    """The last embedding written out by hand: (x0, x2, cos, sin) for the layout (x0, r, x2)."""
    angle = 2 * np.pi * u[:, 1]
    return np.column_stack([u[:, 0], u[:, 2], np.cos(angle) / (2 * np.pi),
                            np.sin(angle) / (2 * np.pi)])


def embedded_thetas(thetas: np.ndarray) -> np.ndarray:
    """Theta rows (log l0, log l1, log l2, log sf2) for the embedded layout (l0, l2, l1, l1)."""
    return np.column_stack([thetas[:, 0], thetas[:, 2], thetas[:, 1], thetas[:, 1], thetas[:, 3]])


@pytest.fixture
def data():
    rng = np.random.default_rng(5)
    x = rng.random((14, 3))
    y = np.sin(2 * np.pi * x[:, 1]) + x[:, 0] - x[:, 2] ** 2
    return x, (y - y.mean()) / y.std(), rng


def test_posterior_equals_a_plain_gp_on_the_circle(data):
    x, y, rng = data
    prior = HyperPrior()
    thetas = prior.sample(3, 3, rng)
    u = np.vstack([rng.random((6, 3)), [[0.4, 0.999, 0.2], [0.4, 0.001, 0.2]]])
    periodic = GaussianProcess(x, y, thetas, prior, PERIODIC)
    plain = GaussianProcess(on_circle(x), y, embedded_thetas(thetas), prior)
    for gradient in (False, True):
        ours, reference = periodic.predict(u, gradient=gradient), plain.predict(on_circle(u))
        np.testing.assert_allclose(ours.mean, reference.mean, atol=1e-9)
        np.testing.assert_allclose(ours.variance, reference.variance, atol=1e-9)


def test_posterior_is_periodic_and_differentiable_across_the_ends(data):
    x, y, rng = data
    prior = HyperPrior()
    gp = GaussianProcess(x, y, prior.sample(3, 2, rng), prior, PERIODIC)
    u = np.array([[0.3, 0.0, 0.6], [0.7, 0.995, 0.1], [0.5, 1.0, 0.5]])
    shifted = u + np.array([0.0, 1.0, 0.0])
    a, b = gp.predict(u), gp.predict(shifted)
    np.testing.assert_allclose(a.mean, b.mean, atol=1e-10)
    np.testing.assert_allclose(gp.predict(u[2:] - [0, 1, 0]).mean, a.mean[:, 2:], atol=1e-10)
    assert_posterior_gradients_match_differences(gp, u)


def test_likelihood_equals_the_gaussian_density_on_the_circle(data):
    x, y, rng = data
    prior = HyperPrior()
    lik = MarginalLikelihood(x, y, prior, PERIODIC)
    thetas = prior.sample(3, 3, rng)
    reference = MarginalLikelihood(on_circle(x), y, prior)
    batched = lik.values(thetas)
    for theta, embedded, value in zip(thetas, embedded_thetas(thetas), batched, strict=True):
        h = prior.unpack(embedded)
        chord = on_circle(x)
        r = np.sqrt((((chord[:, None, :] - chord[None, :, :]) / h.lengthscales) ** 2).sum(-1))
        s = np.sqrt(5) * r
        k = h.signal_variance * (1 + s + s * s / 3) * np.exp(-s) + h.noise_variance * np.eye(len(y))
        ones = np.ones(len(y))
        mean = ones @ np.linalg.solve(k, y) / (ones @ np.linalg.solve(k, ones))
        expected = multivariate_normal(np.full(len(y), mean), k).logpdf(y)
        assert value == pytest.approx(expected, abs=1e-7)
        assert reference.value(embedded) == pytest.approx(expected, abs=1e-7)
        got, grad = lik.value_and_grad(theta)
        assert got == pytest.approx(expected, abs=1e-7)
        eps = 1e-6
        fd = [(lik.value(theta + eps * e) - lik.value(theta - eps * e)) / (2 * eps)
              for e in np.eye(theta.size)]
        np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-5)


def test_distances_go_the_short_way_round():
    u = np.array([[0.5, 0.01, 0.5]])
    points = np.array([[0.5, 0.99, 0.5], [0.5, 0.5, 0.5]])
    np.testing.assert_allclose(max_norm_gaps(u, points, PERIODIC), [[0.02, 0.49]], atol=1e-12)
    np.testing.assert_allclose(max_norm_gaps(u, points), [[0.98, 0.49]], atol=1e-12)
    assert is_duplicate(np.array([[0.5, 1.0, 0.5]]), np.array([[0.5, 0.0, 0.5]]),
                        periodic=PERIODIC)[0]
    # plain coordinates are clipped into the cube, periodic ones wrapped
    np.testing.assert_array_equal(into_cube(np.array([[1.2, -0.25, 1.0]]), PERIODIC),
                                  [[1.0, 0.75, 1.0]])
    np.testing.assert_array_equal(into_cube(np.array([[1.2, -0.25, 1.0]]), None),
                                  [[1.0, 0.0, 1.0]])


def test_sigma_points_are_not_clipped_in_a_periodic_coordinate():
    transform = UnscentedTransform([0.1, 0.1, 0.1], 1.0, PERIODIC)
    points, free = transform.sigma_points(np.array([[0.01, 0.01, 0.5]]))
    assert points[:, 0, 1].min() < 0.0 and free[:, 0, 1].all()  # crosses the end, moves with u
    assert points[:, 0, 0].min() == 0.0 and not free[:, 0, 0].all()  # clipped as before


def seam_objective(x: np.ndarray) -> float:
    """A peak on the seam of the periodic coordinate (at r = 0, i.e. r = 1)."""
    return float(np.cos(2 * np.pi * x[1]) - 4 * (x[0] - 0.3) ** 2)


def test_the_optimizer_finds_a_peak_on_the_seam_from_both_sides():
    space = Space.box([0.0, 0.0], [1.0, 1.0], ["x", "r"])
    opt = BayesianOptimizer(space, seed=3, n_init=6, periodic=(1,), hyperparameters="map")
    asked = []
    for _ in range(20):
        x = opt.ask()
        assert np.all((x >= 0.0) & (x <= 1.0))
        opt.tell(x, seam_objective(x))
        asked.append(x)
    r = np.array(asked)[6:, 1]
    assert opt.best[1] > 0.98  # the peak is 1
    near = np.minimum(r, 1 - r) < 0.1
    assert near.sum() >= 5 and (r[near] > 0.5).any() and (r[near] < 0.5).any()


def test_periodic_settings_are_checked_and_survive_the_state():
    space = Space.box([0.0, 0.0], [1.0, 1.0], ["x", "r"])
    for bad in ((-1,), (1, 1), (True,), (0.5,)):
        with pytest.raises(ValueError, match="periodic"):
            BOSettings(periodic=bad)
    with pytest.raises(ValueError, match="periodic names dimension 2"):
        BayesianOptimizer(space, periodic=(2,))
    opt = BayesianOptimizer(space, seed=1, n_init=3, periodic=[1])
    for _ in range(5):
        x = opt.ask()
        opt.tell(x, seam_objective(x))
    restored = BayesianOptimizer.from_state(opt.state_dict())
    assert restored.settings.periodic == (1,)
    np.testing.assert_array_equal(restored.ask(), opt.ask())
