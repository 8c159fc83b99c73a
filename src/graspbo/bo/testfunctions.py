"""Standard test functions for global optimization (minimization), with their known minima."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.bo.space import Space


@dataclass(frozen=True)
class TestFunction:
    """A function to minimize on a box, with its global minimum value."""

    name: str
    space: Space
    minimum: float
    function: Callable[[FloatArray], float]

    def __call__(self, x: FloatArray) -> float:
        return float(self.function(np.asarray(x, dtype=float)))


def branin(x: FloatArray) -> float:
    """Branin–Hoo on ``[-5, 10] × [0, 15]``; minimum 0.397887 at three points."""
    a, b, c = 1.0, 5.1 / (4 * np.pi**2), 5.0 / np.pi
    r, s, t = 6.0, 10.0, 1.0 / (8 * np.pi)
    return float(a * (x[1] - b * x[0] ** 2 + c * x[0] - r) ** 2 + s * (1 - t) * np.cos(x[0]) + s)


_H_ALPHA = np.array([1.0, 1.2, 3.0, 3.2])
_H6_A = np.array([
    [10, 3, 17, 3.5, 1.7, 8],
    [0.05, 10, 17, 0.1, 8, 14],
    [3, 3.5, 1.7, 10, 17, 8],
    [17, 8, 0.05, 10, 0.1, 14],
])
_H6_P = 1e-4 * np.array([
    [1312, 1696, 5569, 124, 8283, 5886],
    [2329, 4135, 8307, 3736, 1004, 9991],
    [2348, 1451, 3522, 2883, 3047, 6650],
    [4047, 8828, 8732, 5743, 1091, 381],
])


def hartmann(x: FloatArray) -> float:
    """Hartmann function on ``[0, 1]^d`` for ``d = 6`` (or 4: its first four coordinates)."""
    d = x.size
    inner = np.sum(_H6_A[:, :d] * (x - _H6_P[:, :d]) ** 2, axis=1)
    return float(-np.dot(_H_ALPHA, np.exp(-inner)))


BRANIN = TestFunction("branin", Space.box([-5.0, 0.0], [10.0, 15.0]), 0.397887357729739, branin)
HARTMANN6 = TestFunction("hartmann6", Space.box(np.zeros(6), np.ones(6)), -3.32236801141551,
                         hartmann)
#: 4-D Hartmann: the first four coordinates of Hartmann-6, not rescaled (Picheny et al. 2013
#: rescale it); its minimum was located by 300-start L-BFGS-B.
HARTMANN4 = TestFunction("hartmann4", Space.box(np.zeros(4), np.ones(4)), -3.72984058448559,
                         hartmann)
