"""The batched box-constrained Newton minimizer against closed forms and SciPy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize, rosen, rosen_der

from graspbo.bo.box_newton import (
    difference_steps,
    evaluate_with_hessian,
    minimize_batch,
    newton_directions,
)


def quadratic(centre: np.ndarray, curvature: np.ndarray):
    """f(x) = ½ Σ c_i (x_i - centre_i)², batched, with its gradient."""
    def objective(x):
        delta = x - centre
        return 0.5 * (curvature * delta * delta).sum(axis=1), curvature * delta
    return objective


def rosenbrock(x):
    return np.array([rosen(row) for row in x]), np.array([rosen_der(row) for row in x])


def test_interior_minimum_of_an_ill_conditioned_quadratic_is_one_newton_step_from_every_start():
    centre = np.array([0.3, 0.7, 0.55, 0.1])
    objective = quadratic(centre, np.array([1.0, 30.0, 300.0, 3.0]))
    starts = np.random.default_rng(0).random((12, 4))
    result = minimize_batch(objective, starts, np.zeros(4), np.ones(4))
    np.testing.assert_allclose(result.x, np.tile(centre, (12, 1)), atol=1e-8)
    np.testing.assert_allclose(result.f, objective(result.x)[0])
    assert result.iterations.max() <= 2  # the step, then the test that nothing is left


def test_minimum_outside_the_box_ends_on_its_projection():
    # separable (diagonal) quadratic: the box-constrained minimizer is the clipped centre
    centre = np.array([1.4, -0.2, 0.5])
    objective = quadratic(centre, np.array([2.0, 5.0, 1.0]))
    starts = np.random.default_rng(1).random((6, 3))
    result = minimize_batch(objective, starts, np.zeros(3), np.ones(3))
    np.testing.assert_allclose(result.x, np.tile(np.clip(centre, 0, 1), (6, 1)), atol=1e-6)
    assert np.all(result.x >= 0.0) and np.all(result.x <= 1.0)


def test_rosenbrock_matches_scipy_lbfgsb():
    lower, upper = np.full(2, -2.0), np.full(2, 2.0)
    starts = np.array([[-1.2, 1.0], [1.8, -1.5], [0.0, 0.0], [-1.9, 1.9]])
    result = minimize_batch(rosenbrock, starts, lower, upper, max_iter=500)
    np.testing.assert_allclose(result.x, np.ones((4, 2)), atol=1e-4)
    for start, found in zip(starts, result.x, strict=True):
        reference = minimize(rosen, start, jac=rosen_der, method="L-BFGS-B",
                             bounds=list(zip(lower, upper, strict=True)))
        np.testing.assert_allclose(found, reference.x, atol=1e-4)


def test_rows_do_not_interact():
    """A row's path is the same alone and batched with rows that need other numbers of
    iterations and line-search steps (Rosenbrock from far-apart starts)."""
    objective = rosenbrock
    starts = np.array([[-1.2, 1.0], [0.9, 0.8], [1.9, -1.9]])
    batched = minimize_batch(objective, starts, np.full(2, -2.0), np.full(2, 2.0))
    assert len(set(batched.iterations.tolist())) == 3
    for row in range(3):
        alone = minimize_batch(objective, starts[row : row + 1], np.full(2, -2.0),
                               np.full(2, 2.0))
        np.testing.assert_array_equal(alone.x[0], batched.x[row])
        assert alone.iterations[0] == batched.iterations[row]


def test_concave_stretch_does_not_stall():
    """f = -(x - 0.3)² on [0, 1] from just right of its maximum: the minimum is the far
    bound x = 1, reached although no step ever meets positive curvature."""
    def objective(x):
        return -((x[:, 0] - 0.3) ** 2), -2.0 * (x - 0.3)

    result = minimize_batch(objective, np.array([[0.31], [0.9]]), np.zeros(1), np.ones(1))
    np.testing.assert_allclose(result.x[:, 0], 1.0)


def test_a_start_where_the_objective_is_not_finite_is_left_alone():
    def objective(x):
        values, grads = quadratic(np.array([0.5]), np.array([1.0]))(x)
        values = np.where(x[:, 0] < 0.1, np.nan, values)
        return values, grads

    result = minimize_batch(objective, np.array([[0.05], [0.9]]), np.zeros(1), np.ones(1))
    assert result.x[0, 0] == pytest.approx(0.05)
    assert result.iterations[0] == 0
    assert result.x[1, 0] == pytest.approx(0.5, abs=1e-6)


def smooth(x):
    """f = Σ sin(3 x_i) + x_0² x_1 with its gradient, and its Hessian in closed form."""
    value = np.sin(3 * x).sum(axis=1) + x[:, 0] ** 2 * x[:, 1]
    grad = 3 * np.cos(3 * x)
    grad[:, 0] += 2 * x[:, 0] * x[:, 1]
    grad[:, 1] += x[:, 0] ** 2
    return value, grad


def smooth_hessian(x):
    hessian = np.zeros((len(x), x.shape[1], x.shape[1]))
    idx = np.arange(x.shape[1])
    hessian[:, idx, idx] = -9 * np.sin(3 * x)
    hessian[:, 0, 0] += 2 * x[:, 1]
    hessian[:, 0, 1] += 2 * x[:, 0]
    hessian[:, 1, 0] += 2 * x[:, 0]
    return hessian


def test_finite_difference_hessian_matches_the_closed_form():
    x = np.random.default_rng(3).random((5, 3))
    x[0] = [1.0, 1.0, 0.0]  # at the upper bound: backward differences
    steps = difference_steps(x, np.zeros(3), np.ones(3), 1e-6)
    assert np.all(steps[0, :2] < 0) and steps[0, 2] > 0
    assert np.all((x + steps >= 0) & (x + steps <= 1))
    f, g, hessian = evaluate_with_hessian(smooth, x, steps)
    np.testing.assert_allclose(f, smooth(x)[0])
    np.testing.assert_allclose(g, smooth(x)[1])
    np.testing.assert_allclose(hessian, smooth_hessian(x), atol=1e-4)
    np.testing.assert_array_equal(hessian, hessian.transpose(0, 2, 1))


def test_an_indefinite_hessian_still_gives_a_descent_step_and_held_variables_stay():
    rng = np.random.default_rng(5)
    gradient = rng.standard_normal((4, 3))
    a = rng.standard_normal((4, 3, 3))
    hessian = a + a.transpose(0, 2, 1)  # symmetric, indefinite in general
    assert np.any(np.linalg.eigvalsh(hessian) < 0)
    free = np.ones((4, 3), dtype=bool)
    free[1, 2] = False
    direction = newton_directions(gradient, hessian, free)
    assert np.all(np.einsum("ki,ki->k", direction, gradient) < 0)
    assert direction[1, 2] == 0.0
    # where the Hessian is positive definite the step is Newton's own
    spd = np.eye(3) * 2.0 + 0.1
    newton = newton_directions(gradient[:1], spd[None], free[:1])
    np.testing.assert_allclose(newton[0], -np.linalg.solve(spd, gradient[0]))
