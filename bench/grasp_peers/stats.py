"""Summary statistics of benchmark runs: means with Student-t 95 % intervals, comparisons."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Interval:
    """Mean of a sample with its two-sided t confidence interval."""

    mean: float
    low: float
    high: float
    n: int

    @property
    def half_width(self) -> float:
        """Half the interval's width."""
        return 0.5 * (self.high - self.low)

    def overlaps(self, other: Interval) -> bool:
        """Whether the two intervals share a point."""
        return self.low <= other.high and other.low <= self.high


def mean_interval(values, confidence: float = CONFIDENCE) -> Interval:
    """Mean and t interval of ``values`` (a zero-width interval for one value or no spread)."""
    sample = np.asarray(values, dtype=float)
    if sample.size == 0:
        raise ValueError("mean_interval needs at least one value")
    mean = float(sample.mean())
    if sample.size < 2:
        return Interval(mean, mean, mean, 1)
    half = float(stats.t.ppf(0.5 + confidence / 2, sample.size - 1)
                 * sample.std(ddof=1) / np.sqrt(sample.size))
    return Interval(mean, mean - half, mean + half, int(sample.size))


def curve_band(curves: np.ndarray, confidence: float = CONFIDENCE) -> tuple[np.ndarray, ...]:
    """Pointwise mean and t interval of runs ``(n_runs, n_trials)``: ``(mean, low, high)``."""
    curves = np.asarray(curves, dtype=float)
    mean = curves.mean(axis=0)
    if curves.shape[0] < 2:
        return mean, mean, mean
    half = (stats.t.ppf(0.5 + confidence / 2, curves.shape[0] - 1)
            * curves.std(axis=0, ddof=1) / np.sqrt(curves.shape[0]))
    return mean, mean - half, mean + half


def difference_interval(a, b, confidence: float = CONFIDENCE) -> Interval:
    """Welch interval of ``mean(a) - mean(b)`` (independent samples, unequal variances)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    diff = float(a.mean() - b.mean())
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    se = float(np.sqrt(va + vb))
    if se == 0.0:
        return Interval(diff, diff, diff, a.size + b.size)
    dof = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = float(stats.t.ppf(0.5 + confidence / 2, dof) * se)
    return Interval(diff, diff - half, diff + half, a.size + b.size)
