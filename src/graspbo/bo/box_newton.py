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
    """Minimize from every row of ``starts (k, d)`` within ``[lower, upper]`` (see module)."""
    x = np.clip(np.array(starts, dtype=float), lower, upper)
    k, dim = x.shape
    f, g = objective(x)
    f, g = np.array(f, dtype=float), np.array(g, dtype=float)
    pairs = _Pairs(k, memory, dim)
    running = np.isfinite(f)
    iterations = np.zeros(k, dtype=np.int64)
    for _ in range(max_iter):
        free = _free(x, g, lower, upper)
        projected = np.where(free, g, 0.0)
        running &= np.abs(projected).max(axis=1) > gtol
        rows = np.flatnonzero(running)
        if not rows.size:
            break
        iterations[rows] += 1
        direction = pairs.direction(rows, projected[rows], free[rows])
        x_new, f_new, g_new, found = _line_search(objective, x[rows], f[rows], g[rows],
                                                  direction, lower, upper)
        step = x_new - x[rows]
        magnitude = np.maximum.reduce([np.abs(f[rows]), np.abs(f_new), np.ones(rows.size)])
        small_decrease = f[rows] - f_new <= ftol * magnitude
        pairs.add(rows[found], step[found], (g_new - g[rows])[found])
        x[rows], f[rows], g[rows] = x_new, f_new, g_new
        done = ~found | small_decrease | (np.abs(step).max(axis=1) <= xtol)
        running[rows[done]] = False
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
        """``-H g`` over the free variables of ``rows`` by the two-loop recursion; a scaled
        steepest-descent step where a row has no usable pair or the result is no descent."""
        s = self.s[rows] * free[:, None, :]
        y = self.y[rows] * free[:, None, :]
        sy = np.einsum("kmi,kmi->km", s, y)
        usable = (np.arange(s.shape[1])[None, :] < self.count[rows][:, None]) & (sy > 0.0)
        rho = np.where(usable, 1.0 / np.where(usable, sy, 1.0), 0.0)
        q = gradient.copy()
        alpha = np.zeros(rho.shape)
        for j in range(s.shape[1]):  # newest to oldest
            alpha[:, j] = rho[:, j] * np.einsum("ki,ki->k", s[:, j], q)
            q -= alpha[:, j, None] * y[:, j]
        newest = np.argmax(usable, axis=1)  # the first usable pair is the newest one
        has_pair = usable.any(axis=1)
        s0, y0 = s[np.arange(len(rows)), newest], y[np.arange(len(rows)), newest]
        yy = np.einsum("ki,ki->k", y0, y0)
        gamma = np.where(has_pair, np.einsum("ki,ki->k", s0, y0) / np.where(has_pair, yy, 1.0),
                         1.0)
        r = gamma[:, None] * q
        for j in reversed(range(s.shape[1])):  # oldest to newest
            beta = rho[:, j] * np.einsum("ki,ki->k", y[:, j], r)
            r += (alpha[:, j] - beta)[:, None] * s[:, j]
        direction = -r * free
        steepest = ~has_pair | (np.einsum("ki,ki->k", direction, gradient) >= 0.0)
        first_step = _FIRST_STEP / np.abs(gradient[steepest]).max(axis=1)
        direction[steepest] = -gradient[steepest] * first_step[:, None]
        out: FloatArray = direction
        return out


def _line_search(    objective: BatchObjective, x: FloatArray, f: FloatArray, g: FloatArray,
    direction: FloatArray, lower: FloatArray, upper: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    """Backtracking along the projected path ``P(x + t d)``, ``t = 1, 1/2, ...``: the first
    point with ``f <= f(x) + c g·(P(x + t d) - x)``, for every row at once. Rows whose search
    fails keep their point (``found`` False)."""
    x_new, f_new, g_new = x.copy(), f.copy(), g.copy()
    found = np.zeros(len(x), dtype=bool)
    searching = np.arange(len(x))
    t = np.ones(len(x))
    for _ in range(_MAX_HALVINGS):
        trial = np.clip(x[searching] + t[searching, None] * direction[searching], lower, upper)
        f_trial, g_trial = objective(trial)
        predicted = np.einsum("ki,ki->k", g[searching], trial - x[searching])
        accept = np.isfinite(f_trial) & (f_trial <= f[searching] + _ARMIJO * predicted)
        accept &= predicted < 0.0
        done = searching[accept]
        x_new[done], f_new[done], g_new[done] = trial[accept], f_trial[accept], g_trial[accept]
        found[done] = True
        searching = searching[~accept]
        if not searching.size:
            break
        t[searching] *= 0.5
    return x_new, f_new, g_new, found
