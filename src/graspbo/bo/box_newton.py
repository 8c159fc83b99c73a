"""Many independent box-constrained quasi-Newton minimizations, advanced together.

Polishing the starts of an acquisition as one joint problem (the sum of their values, one SciPy
L-BFGS-B run) couples problems that separate: one shared curvature model and line search, so a
start on a flat stretch slows every other one and the joint run ends at its iteration limit
before most starts have converged. Here each start has its own limited-memory BFGS estimate
(its last ``memory`` curvature pairs), its own projected line search and its own stopping test,
while every step evaluates all the unfinished starts in one vectorized call of the objective.

Per start, an iteration is a projected quasi-Newton step for bound constraints (Bertsekas
1982): variables at a bound whose gradient points outward are held, the L-BFGS direction (the
two-loop recursion, Nocedal & Wright 2006, Alg. 7.4, over the free variables) is taken in the
free ones, and a backtracking (Armijo) search along the projected path picks the step. Because
the initial scaling comes from the latest pair and old pairs are dropped, one wild pair (a first
step off a steep slope onto a plateau) does not shrink every later step, and a step that meets
no positive curvature (a concave stretch) restarts the memory.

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
_MAX_HALVINGS = 30
_FIRST_STEP = 0.1  # sup-norm length of the first (steepest-descent) step, in box units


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


def minimize_batch(
    objective: BatchObjective,
    starts: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    *,
    max_iter: int = 100,
    memory: int = 10,
    gtol: float = 1e-5,
    ftol: float = 2.2e-9,
    xtol: float = 1e-10,
) -> BatchResult:
    """Minimize from every row of ``starts (k, d)`` within ``[lower, upper]`` (see module).

    Every round evaluates one trial point per unfinished row: the first point along a new
    direction, or the next halving of a line search that has not yet found a sufficient
    decrease. Rows are at different stages of their own runs, so the rounds needed are those of
    the longest run, not a sum over iterations of the slowest line search.
    """
    x = np.clip(np.array(starts, dtype=float), lower, upper)
    k, dim = x.shape
    f, g = objective(x)
    f, g = np.array(f, dtype=float), np.array(g, dtype=float)
    pairs = _Pairs(k, memory, dim)
    running = np.isfinite(f)
    iterations = np.zeros(k, dtype=np.int64)
    direction = np.zeros((k, dim))
    step_length = np.ones(k)
    halvings = np.zeros(k, dtype=np.int64)
    searching = np.zeros(k, dtype=bool)  # in a line search (its direction is set)
    while True:
        # rows between iterations: stop the converged ones, give the others a direction
        rows = np.flatnonzero(running & ~searching)
        free = _free(x[rows], g[rows], lower, upper)
        projected = np.where(free, g[rows], 0.0)
        going = (np.abs(projected).max(axis=1) > gtol) & (iterations[rows] < max_iter)
        running[rows[~going]] = False  # converged, or out of iterations
        rows, free, projected = rows[going], free[going], projected[going]
        if rows.size:
            direction[rows] = pairs.direction(rows, projected, free)
            step_length[rows], halvings[rows] = 1.0, 0
            iterations[rows] += 1
            searching[rows] = True
        rows = np.flatnonzero(running)
        if not rows.size:
            break
        trial = np.clip(x[rows] + step_length[rows, None] * direction[rows], lower, upper)
        f_trial, g_trial = objective(trial)
        step = trial - x[rows]
        predicted = np.einsum("ki,ki->k", g[rows], step)
        accept = (np.isfinite(f_trial) & (predicted < 0.0)
                  & (f_trial <= f[rows] + _ARMIJO * predicted))
        done = rows[accept]
        magnitude = np.maximum.reduce([np.abs(f[done]), np.abs(f_trial[accept]),
                                       np.ones(done.size)])
        small_decrease = f[done] - f_trial[accept] <= ftol * magnitude
        pairs.add(done, step[accept], g_trial[accept] - g[done])
        x[done], f[done], g[done] = trial[accept], f_trial[accept], g_trial[accept]
        searching[done] = False
        running[done[small_decrease | (np.abs(step[accept]).max(axis=1) <= xtol)]] = False
        backtrack = rows[~accept]
        step_length[backtrack] *= 0.5
        halvings[backtrack] += 1
        running[backtrack[halvings[backtrack] >= _MAX_HALVINGS]] = False  # the search failed
    return BatchResult(x=x, f=f, iterations=iterations)


class _Pairs:
    """The last ``memory`` curvature pairs ``(s, y)`` of every row, newest first."""

    def __init__(self, n_rows: int, memory: int, dim: int) -> None:
        self.s = np.zeros((n_rows, memory, dim))
        self.y = np.zeros((n_rows, memory, dim))
        self.count = np.zeros(n_rows, dtype=np.int64)

    def add(self, rows: IntArray, step: FloatArray, change: FloatArray) -> None:
        """Store the pairs of ``rows`` whose curvature ``sᵀy`` is positive; a row whose step met
        no positive curvature (a concave stretch) forgets its pairs, so its next step is a
        scaled steepest-descent one again instead of one shrunk by stale curvature."""
        curvature = np.einsum("ki,ki->k", step, change)
        scale = np.linalg.norm(step, axis=1) * np.linalg.norm(change, axis=1)
        keep = curvature > 1e-12 * scale
        self.count[rows[~keep]] = 0
        rows = rows[keep]
        self.s[rows] = np.roll(self.s[rows], 1, axis=1)
        self.y[rows] = np.roll(self.y[rows], 1, axis=1)
        self.s[rows, 0], self.y[rows, 0] = step[keep], change[keep]
        self.count[rows] = np.minimum(self.count[rows] + 1, self.s.shape[1])

    def direction(self, rows: IntArray, gradient: FloatArray, free: BoolArray) -> FloatArray:
        """``-H g`` over the free variables of ``rows``, with the L-BFGS inverse Hessian in its
        compact form (Byrd, Nocedal & Schnabel 1994; Nocedal & Wright 2006, Eq. 7.24), so the
        cost does not grow with the memory; a scaled steepest-descent step where a row has no
        usable pair or the result is no descent."""
        # pairs oldest first, restricted to the free variables; unusable ones zeroed
        s = (self.s[rows] * free[:, None, :])[:, ::-1]
        y = (self.y[rows] * free[:, None, :])[:, ::-1]
        memory = s.shape[1]
        sy = np.einsum("kmi,kni->kmn", s, y)  # sᵢᵀyⱼ
        curvature = np.diagonal(sy, axis1=1, axis2=2)
        stored = np.arange(memory)[::-1][None, :] < self.count[rows][:, None]
        usable = stored & (curvature > 0.0)
        s, y = s * usable[:, :, None], y * usable[:, :, None]
        has_pair = usable.any(axis=1)
        newest = memory - 1 - np.argmax(usable[:, ::-1], axis=1)
        at = np.arange(len(rows))
        s_new, y_new = s[at, newest], y[at, newest]
        yy_new = np.einsum("ki,ki->k", y_new, y_new)
        gamma = np.where(has_pair, np.einsum("ki,ki->k", s_new, y_new)
                         / np.where(has_pair, yy_new, 1.0), 1.0)
        both = usable[:, :, None] & usable[:, None, :]
        upper = np.triu(np.where(both, sy, 0.0))
        upper[:, np.arange(memory), np.arange(memory)] = np.where(usable, curvature, 1.0)
        diagonal = np.where(usable, curvature, 0.0)
        s_g = np.einsum("kmi,ki->km", s, gradient)
        y_g = np.einsum("kmi,ki->km", y, gradient)
        inner = np.linalg.solve(upper, s_g[:, :, None])[:, :, 0]  # R⁻¹ Sᵀg
        middle = (diagonal * inner + gamma[:, None] * np.einsum("kmi,kni,kn->km", y, y, inner)
                  - gamma[:, None] * y_g)
        outer = np.linalg.solve(upper.transpose(0, 2, 1), middle[:, :, None])[:, :, 0]
        hg = (gamma[:, None] * gradient + np.einsum("kmi,km->ki", s, outer)
              - gamma[:, None] * np.einsum("kmi,km->ki", y, inner))
        direction: FloatArray = -hg * free
        steepest = ~has_pair | (np.einsum("ki,ki->k", direction, gradient) >= 0.0)
        first_step = _FIRST_STEP / np.abs(gradient[steepest]).max(axis=1)
        direction[steepest] = -gradient[steepest] * first_step[:, None]
        return direction
