"""Coordinate-wise slice sampling (Neal 2003) with stepping out and shrinkage."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graspbo.arrays import FloatArray

LogDensity = Callable[[FloatArray], float]


def slice_sweep(
    log_density: LogDensity,
    x: FloatArray,
    log_p: float,
    rng: np.random.Generator,
    *,
    widths: FloatArray,
    lower: FloatArray,
    upper: FloatArray,
    max_steps_out: int = 8,
) -> tuple[FloatArray, float]:
    """One sweep: update every coordinate once, in a random order.

    Parameters
    ----------
    log_density
        Unnormalized log density; ``-inf`` outside its support.
    x, log_p
        Current state (a point of positive density) and its log density.
    widths
        Initial interval width per coordinate.
    lower, upper
        Bounds of the support; the stepping-out interval is truncated to them.
    max_steps_out
        Limit on the total stepping-out steps per coordinate (Neal's ``m``).

    Returns
    -------
    The new state and its log density.
    """
    x = np.array(x, dtype=float)
    for j in rng.permutation(x.size):
        level = log_p - rng.exponential()
        left = x[j] - widths[j] * rng.random()
        right = left + widths[j]
        steps_left = int(rng.integers(max_steps_out))
        steps_right = max_steps_out - 1 - steps_left
        probe = x.copy()
        while steps_left > 0 and left > lower[j]:
            probe[j] = left
            if log_density(probe) <= level:
                break
            left -= widths[j]
            steps_left -= 1
        while steps_right > 0 and right < upper[j]:
            probe[j] = right
            if log_density(probe) <= level:
                break
            right += widths[j]
            steps_right -= 1
        left, right = max(left, lower[j]), min(right, upper[j])
        while True:
            probe[j] = left + (right - left) * rng.random()
            value = log_density(probe)
            if value > level:
                x, log_p = probe, value
                break
            if probe[j] < x[j]:
                left = probe[j]
            else:
                right = probe[j]
            if right - left < 1e-12:  # interval collapsed onto the current point
                break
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
    """Draw ``n_samples`` states of one chain, shape ``(n_samples, dim)``.

    ``burn_in`` sweeps are discarded first, then every ``thin``-th sweep is kept.

    Raises
    ------
    ValueError
        If the density is not positive at ``x0``.
    """
    x = np.array(x0, dtype=float).reshape(-1)
    log_p = log_density(x)
    if not np.isfinite(log_p):
        raise ValueError(f"the starting point must have positive density, got log p = {log_p}")
    dim = x.size
    w = np.broadcast_to(np.asarray(widths, dtype=float), (dim,))
    lo = np.broadcast_to(np.asarray(lower, dtype=float), (dim,))
    hi = np.broadcast_to(np.asarray(upper, dtype=float), (dim,))
    out = np.empty((n_samples, dim))
    for sweep in range(burn_in + n_samples * thin):
        x, log_p = slice_sweep(log_density, x, log_p, rng, widths=w, lower=lo, upper=hi)
        kept = sweep - burn_in
        if kept >= 0 and (kept + 1) % thin == 0:
            out[kept // thin] = x
    return out
