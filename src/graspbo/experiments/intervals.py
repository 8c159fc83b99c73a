"""Intervals of differences, for judging a paper's claim by the difference it is about.

A claim "A beats B" agrees when the 95 % interval of ``mean(A) - mean(B)`` lies above 0,
disagrees when it lies below, and is undecided when it contains 0: point means of ten runs
decide nothing on their own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats


@dataclass(frozen=True)
class Interval:
    """An estimate and its interval ``[low, high]``."""

    estimate: float
    low: float
    high: float

    def verdict(self) -> bool | None:
        """True above 0, False below 0, None when the interval contains 0."""
        if self.low > 0.0:
            return True
        if self.high < 0.0:
            return False
        return None

    def text(self, digits: int = 3) -> str:
        """``"+0.123 [0.010, 0.236]"``."""
        return f"{self.estimate:+.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"


def mean_difference(a: ArrayLike, b: ArrayLike, level: float = 0.95) -> Interval:
    """Welch's interval of ``mean(a) - mean(b)`` (unequal variances).

    Raises
    ------
    ValueError
        When either sample has fewer than two values.
    """
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.size < 2 or y.size < 2:
        raise ValueError("each sample needs at least two values for an interval")
    vx, vy = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    difference = float(x.mean() - y.mean())
    se = math.sqrt(vx + vy)
    if se == 0.0:
        return Interval(difference, difference, difference)
    dof = (vx + vy) ** 2 / (vx**2 / (x.size - 1) + vy**2 / (y.size - 1))
    half = float(stats.t.ppf(0.5 + level / 2.0, dof)) * se
    return Interval(difference, difference - half, difference + half)


def _wilson(k: int, n: int, z: float) -> tuple[float, float]:
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def proportion_difference(k1: int, n1: int, k2: int, n2: int,
                          level: float = 0.95) -> Interval:
    """Newcombe's hybrid Wilson interval of ``k1/n1 - k2/n2`` (e.g. lift rates).

    Raises
    ------
    ValueError
        For an empty sample or counts outside ``[0, n]``.
    """
    if n1 < 1 or n2 < 1 or not (0 <= k1 <= n1 and 0 <= k2 <= n2):
        raise ValueError(f"need 0 <= k <= n and n >= 1; got {k1}/{n1}, {k2}/{n2}")
    z = float(stats.norm.ppf(0.5 + level / 2.0))
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = _wilson(k1, n1, z)
    l2, u2 = _wilson(k2, n2, z)
    difference = p1 - p2
    low = difference - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    high = difference + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return Interval(difference, low, high)


__all__ = ["Interval", "mean_difference", "proportion_difference"]
