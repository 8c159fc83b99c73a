"""Many independent box-constrained Newton minimizations, advanced together.

Polishing the starts of an acquisition as one joint problem (the sum of their values, one SciPy
L-BFGS-B run) couples problems that separate: one shared curvature model and line search, so a
start on a flat stretch slows every other one. Here each start has its own Newton iteration,
line search and stopping test, while every round evaluates all the unfinished starts in one
vectorized call of the objective.

An acquisition in a few dimensions costs about as much for forty points as for eight (the
call's fixed overhead dominates), so each round also evaluates the gradient at ``d`` points a
small step ``h`` from every trial point, one per coordinate. Their differences give the Hessian
at the trial point (forward differences of the analytic gradient, symmetrized), and an accepted
trial point starts the next iteration with an exact-to-``O(h)`` Hessian: Newton's method, which
converges quadratically near a minimum (on a grasp search's rugged log-EI, a median of 10
iterations per start where the compact L-BFGS it replaced took 26). Where the call is dominated
by arithmetic instead (many data points, or unscented EI's sigma points on a smooth function),
the ``d + 1`` points per round cost more than the rounds saved.

Per start, an iteration is a projected Newton step for bound constraints (Bertsekas 1982):
variables at a bound whose gradient points outward are held, and the step in the free ones
solves the Newton system with the Hessian's eigenvalues replaced by their absolute values,
floored (Nocedal & Wright 2006, Sec. 3.4; the "saddle-free" form, Dauphin et al. 2014), so a
concave or indefinite stretch still gives a descent step whose length follows the curvature. A
backtracking (Armijo) search along the projected path picks the step, each reduction by the
minimizer of the quadratic through ``f(0)``, ``f'(0)`` and the rejected value, kept within
``[0.1, 0.5]`` of the last trial (Nocedal & Wright 2006, Sec. 3.5).

Stops: the projected gradient below ``gtol`` (sup norm), a relative decrease of ``f`` below
``ftol`` (SciPy's default ``factr`` test), a step below ``xtol``, a failed line search or
``max_iter`` iterations.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspbo.arrays import BoolArray, FloatArray, IntArray

#: Values ``(k,)`` and gradients ``(k, d)`` of a batch of points ``(k, d)``.
BatchObjective = Callable[[FloatArray], tuple[FloatArray, FloatArray]]

_ARMIJO = 1e-4  # sufficient-decrease constant of the line search
_MAX_REDUCTIONS = 30
_SHRINK_BOUNDS = (0.1, 0.5)  # a rejected step is cut to this range of its length
_EIGEN_FLOOR = 1e-8  # eigenvalues below this fraction of the largest one are raised to it


@dataclass(frozen=True)
class BatchResult:
    """End points ``x (k, d)``, their values ``f (k,)`` and iterations used ``(k,)``."""

    x: FloatArray
    f: FloatArray
    iterations: IntArray


def _free(x: FloatArray, g: FloatArray, lower: FloatArray, upper: FloatArray) -> BoolArray:
    """Variables not held at a bound (a bound is held when the gradient pushes out of the box)."""
    held = ((x <= lower) & (g > 0)) | ((x >= upper) & (g < 0))
    free: BoolArray = ~held
    return free


def _finite(f: FloatArray, g: FloatArray) -> BoolArray:
    """Rows whose value and every gradient entry are finite."""
    finite: BoolArray = np.isfinite(f) & np.all(np.isfinite(g), axis=1)
    return finite


def difference_steps(x: FloatArray, lower: FloatArray, upper: FloatArray,
                     relative_step: float) -> FloatArray:
    """Signed finite-difference steps ``(k, d)``: ``relative_step`` times the box width,
    backward where a forward step would leave the box."""
    h = relative_step * (upper - lower)
    steps: FloatArray = np.where(x + h <= upper, h, -h)
    return steps


def evaluate_with_hessian(objective: BatchObjective, x: FloatArray, steps: FloatArray
                          ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Values ``(k,)``, gradients ``(k, d)`` and finite-difference Hessians ``(k, d, d)`` at
    ``x (k, d)``, from one objective call at the ``k (d + 1)`` points ``x`` and
    ``x + steps_i e_i``."""
    k, dim = x.shape
    shifted = x[:, None, :] + steps[:, :, None] * np.eye(dim)[None, :, :]  # (k, d, d)
    values, grads = objective(np.vstack([x, shifted.reshape(k * dim, dim)]))
    f, g = np.array(values[:k], dtype=float), np.array(grads[:k], dtype=float)
    columns = (grads[k:].reshape(k, dim, dim) - g[:, None, :]) / steps[:, :, None]
    hessian = 0.5 * (columns + columns.transpose(0, 2, 1))
    return f, g, hessian


def newton_directions(gradient: FloatArray, hessian: FloatArray, free: BoolArray) -> FloatArray:
    """Newton steps ``(k, d)`` in the free variables, with ``|eigenvalues|`` floored.

    The Hessian is restricted to the free variables (held ones get an identity block and a zero
    gradient, so their step is zero); a Hessian with a non-finite entry gives the steepest
    descent direction instead.
    """
    both = free[:, :, None] & free[:, None, :]
    dim = gradient.shape[1]
    restricted = np.where(both, hessian, 0.0) + np.where(free, 0.0, 1.0)[:, :, None] * np.eye(dim)
    finite = np.all(np.isfinite(restricted), axis=(1, 2))
    restricted[~finite] = np.eye(dim)
    eigenvalues, vectors = np.linalg.eigh(restricted)
    magnitude = np.abs(eigenvalues)
    floor = _EIGEN_FLOOR * np.maximum(magnitude.max(axis=1, keepdims=True), 1e-300)
    projected = np.where(free, gradient, 0.0)
    coordinates = np.einsum("kij,ki->kj", vectors, projected) / np.maximum(magnitude, floor)
    direction: FloatArray = -np.einsum("kij,kj->ki", vectors, coordinates) * free
    return direction


def minimize_batch(
    objective: BatchObjective,
    starts: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    max_iter: int = 100,
    gtol: float = 1e-5,
    ftol: float = 2.2e-9,
    xtol: float = 1e-10,
    relative_step: float = 1e-6,
) -> BatchResult:
    """Minimize from every row of ``starts (k, d)`` within ``[lower, upper]`` (see module).

    Every round evaluates one trial point per unfinished row (the Newton point of a new
    iteration, or the next reduction of a line search that has not yet found a sufficient
    decrease) together with its ``d`` finite-difference neighbours. Rows are at different
    stages of their own runs, so the rounds needed are those of the longest run.

    Parameters
    ----------
    relative_step
        Finite-difference step of the Hessian, as a fraction of the box's width (default 1e-6).
    """
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    x = np.clip(np.array(starts, dtype=float), lower, upper)
    k, dim = x.shape
    f, g, hessian = evaluate_with_hessian(objective, x,
                                          difference_steps(x, lower, upper, relative_step))
    running = _finite(f, g)
    iterations = np.zeros(k, dtype=np.int64)
    direction = np.zeros((k, dim))
    step_length = np.ones(k)
    reductions = np.zeros(k, dtype=np.int64)
    searching = np.zeros(k, dtype=bool)  # in a line search (its direction is set)
    width = upper - lower
    while True:
        # rows between iterations: stop the converged ones, give the others a direction
        rows = np.flatnonzero(running & ~searching)
        free = _free(x[rows], g[rows], lower, upper)
        projected = np.where(free, g[rows], 0.0)
        going = (np.abs(projected).max(axis=1) > gtol) & (iterations[rows] < max_iter)
        running[rows[~going]] = False  # converged, or out of iterations
        rows, free = rows[going], free[going]
        if rows.size:
            newton = newton_directions(g[rows], hessian[rows], free)
            # no first trial point farther than the box is wide
            reach = np.max(np.abs(newton) / width, axis=1)
            direction[rows] = newton / np.maximum(reach, 1.0)[:, None]
            step_length[rows], reductions[rows] = 1.0, 0
            iterations[rows] += 1
            searching[rows] = True
        rows = np.flatnonzero(running)
        if not rows.size:
            break
        trial = np.clip(x[rows] + step_length[rows, None] * direction[rows], lower, upper)
        neighbours = difference_steps(trial, lower, upper, relative_step)
        f_trial, g_trial, h_trial = evaluate_with_hessian(objective, trial, neighbours)
        step = trial - x[rows]
        predicted = np.einsum("ki,ki->k", g[rows], step)
        accept = (_finite(f_trial, g_trial) & (predicted < 0.0)
                  & (f_trial <= f[rows] + _ARMIJO * predicted))
        done = rows[accept]
        magnitude = np.maximum.reduce([np.abs(f[done]), np.abs(f_trial[accept]),
                                       np.ones(done.size)])
        small_decrease = f[done] - f_trial[accept] <= ftol * magnitude
        x[done], f[done], g[done] = trial[accept], f_trial[accept], g_trial[accept]
        hessian[done] = h_trial[accept]
        searching[done] = False
        running[done[small_decrease | (np.abs(step[accept]).max(axis=1) <= xtol)]] = False
        reject = ~accept
        backtrack = rows[reject]
        step_length[backtrack] *= _shrink_factors(f[backtrack], f_trial[reject],
                                                  predicted[reject])
        reductions[backtrack] += 1
        running[backtrack[reductions[backtrack] >= _MAX_REDUCTIONS]] = False  # search failed
    return BatchResult(x=x, f=f, iterations=iterations)


def _shrink_factors(f: FloatArray, f_trial: FloatArray, predicted: FloatArray) -> FloatArray:
    """Factors ``(k,)`` that cut rejected steps: the minimizer of the quadratic through the
    value ``f``, the slope along the step (``predicted``, its first-order change) and the
    trial value, within :data:`_SHRINK_BOUNDS`; the largest cut where that is undefined."""
    curvature = f_trial - f - predicted
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = -predicted / (2.0 * curvature)
    defined = (curvature > 0.0) & (predicted < 0.0) & np.isfinite(factor)
    clipped: FloatArray = np.clip(np.where(defined, factor, _SHRINK_BOUNDS[0]), *_SHRINK_BOUNDS)
    return clipped
