"""Coordinate-wise slice sampling (Neal 2003) with stepping out and shrinkage, for an ensemble
of independent chains advanced in lockstep.

Every chain follows the univariate slice-sampling update of its own coordinate at each step of
a sweep (its own random order, level, interval and draws); the chains only share the calls to the
log density, which receives all the points probed at one step as one batch. That is what makes
many chains cheap: the GP likelihood factorizes a batch of covariances in one call.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graspbo.arrays import BoolArray, FloatArray, IntArray

#: Log densities of the rows of a ``(c, dim)`` array, shape ``(c,)``; ``-inf`` off the support.
LogDensity = Callable[[FloatArray], FloatArray]

#: An interval narrower than this has collapsed onto the current point.
_COLLAPSED = 1e-12


_OUTWARD = np.array([-1.0, 1.0])  # the directions of the left and right interval edges


def _step_out(log_density: LogDensity, x: FloatArray, coordinate: IntArray, edges: FloatArray,
              step: FloatArray, steps: IntArray, level: FloatArray,
              limits: FloatArray) -> FloatArray:
    """Move the left and right edges ``(c, 2)`` of every chain's interval outward by ``step``
    until the density at an edge is below the chain's level, that side's step budget ``steps
    (c, 2)`` is spent or the edge passes its limit ``(c, 2)``; both sides in the same batches."""
    edges, steps = edges.copy(), steps.copy()
    active: BoolArray = (steps > 0) & (_OUTWARD * (limits - edges) > 0)
    while active.any():
        chain, side = np.nonzero(active)
        probe = x[chain].copy()
        probe[np.arange(len(chain)), coordinate[chain]] = edges[chain, side]
        inside = log_density(probe) > level[chain]
        edges[chain[inside], side[inside]] += _OUTWARD[side[inside]] * step[chain[inside]]
        steps[chain, side] -= 1
        active[chain[~inside], side[~inside]] = False
        active &= (steps > 0) & (_OUTWARD * (limits - edges) > 0)
    return edges


def slice_sweep(
    log_density: LogDensity,
    x: FloatArray,
    log_p: FloatArray,
    rng: np.random.Generator,
    *,
    widths: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    max_steps_out: int = 8,
) -> tuple[FloatArray, FloatArray]:
    """One sweep of every chain: each updates all its coordinates once, in its own random order.

    Parameters
    ----------
    log_density
        Unnormalized log density of a batch of points (see :data:`LogDensity`).
    x, log_p
        Current states ``(c, dim)`` (points of positive density) and their log densities ``(c,)``.
    widths
        Initial interval width per coordinate ``(dim,)``.
    lower, upper
        Bounds of the support ``(dim,)``; the stepping-out interval is truncated to them.
    max_steps_out
        Limit on the total stepping-out steps per coordinate (Neal's ``m``).

    Returns
    -------
    The new states and their log densities.
    """
    x = np.array(x, dtype=float)
    log_p = np.array(log_p, dtype=float)
    n_chains, dim = x.shape
    chains = np.arange(n_chains)
    orders = rng.permuted(np.tile(np.arange(dim), (n_chains, 1)), axis=1)
    for position in range(dim):
        coordinate = orders[:, position]
        current = x[chains, coordinate]
        width, lo, hi = widths[coordinate], lower[coordinate], upper[coordinate]
        level = log_p - rng.exponential(size=n_chains)
        left = current - width * rng.random(n_chains)
        steps_left = rng.integers(max_steps_out, size=n_chains)
        edges = _step_out(log_density, x, coordinate, np.stack([left, left + width], axis=1),
                          width, np.stack([steps_left, max_steps_out - 1 - steps_left], axis=1),
                          level, np.stack([lo, hi], axis=1))
        left, right = np.maximum(edges[:, 0], lo), np.minimum(edges[:, 1], hi)
        shrinking = np.ones(n_chains, dtype=bool)
        while shrinking.any():
            rows = chains[shrinking]
            probe = x[rows].copy()
            proposal = left[rows] + (right[rows] - left[rows]) * rng.random(len(rows))
            probe[np.arange(len(rows)), coordinate[rows]] = proposal
            values = log_density(probe)
            accepted = values > level[rows]
            x[rows[accepted]] = probe[accepted]
            log_p[rows[accepted]] = values[accepted]
            rejected = rows[~accepted]
            below = proposal[~accepted] < current[rejected]
            left[rejected[below]] = proposal[~accepted][below]
            right[rejected[~below]] = proposal[~accepted][~below]
            shrinking[rows[accepted]] = False
            shrinking[rejected[right[rejected] - left[rejected] < _COLLAPSED]] = False
    return x, log_p


def slice_sample(
    log_density: LogDensity,
    x0: FloatArray,
    n_samples: int,
    rng: np.random.Generator,
    *,
    widths: FloatArray | float = 1.0,
    lower: FloatArray | float = -np.inf,
    upper: FloatArray | float = np.inf,
    burn_in: int = 0,
    thin: int = 1,
) -> FloatArray:
    """Draw ``n_samples`` states of one chain started at ``x0 (dim,)``, shape ``(n_samples, dim)``.

    ``burn_in`` sweeps are discarded first, then every ``thin``-th sweep is kept.

    Raises
    ------
    ValueError
        If the density is not positive at ``x0``.
    """
    x = np.array(x0, dtype=float).reshape(1, -1)
    log_p = log_density(x)
    if not np.isfinite(log_p[0]):
        raise ValueError(f"the starting point must have positive density, got log p = {log_p[0]}")
    dim = x.shape[1]
    w = np.broadcast_to(np.asarray(widths, dtype=float), (dim,))
    lo = np.broadcast_to(np.asarray(lower, dtype=float), (dim,))
    hi = np.broadcast_to(np.asarray(upper, dtype=float), (dim,))
    out = np.empty((n_samples, dim))
    for sweep in range(burn_in + n_samples * thin):
        x, log_p = slice_sweep(log_density, x, log_p, rng, widths=w, lower=lo, upper=hi)
        kept = sweep - burn_in
        if kept >= 0 and (kept + 1) % thin == 0:
            out[kept // thin] = x[0]
    return out
