"""Space-filling point sets on the unit cube: scrambled Sobol and Latin hypercube."""

from __future__ import annotations

import warnings

import numpy as np
from scipy.stats import qmc

from graspbo.arrays import FloatArray


def sobol_points(dim: int, n: int, rng: np.random.Generator, *, skip: int = 0) -> FloatArray:
    """Points ``skip .. skip+n-1`` of one scrambled Sobol sequence drawn from ``rng``.

    The same ``rng`` state gives the same sequence, so a prefix never changes when more points
    are requested. Shape ``(n, dim)``.
    """
    engine = qmc.Sobol(dim, scramble=True, seed=rng)
    if skip:
        engine.fast_forward(skip)
    with warnings.catch_warnings():
        # balance needs powers of two; a design of any size is still a valid Sobol prefix
        warnings.filterwarnings("ignore", message=".*balance properties.*")
        points: FloatArray = engine.random(n)  # scipy is untyped: float64 (n, dim)
        return points


def latin_hypercube(dim: int, n: int, rng: np.random.Generator) -> FloatArray:
    """A Latin hypercube sample of ``n`` points, shape ``(n, dim)``."""
    points: FloatArray = qmc.LatinHypercube(dim, seed=rng).random(n)  # scipy is untyped
    return points


def initial_design(kind: str, dim: int, n: int, rng: np.random.Generator) -> FloatArray:
    """``n`` initial points of kind ``"sobol"`` or ``"lhs"``."""
    if kind == "sobol":
        return sobol_points(dim, n, rng)
    if kind == "lhs":
        return latin_hypercube(dim, n, rng)
    raise ValueError(f"initial_design must be 'sobol' or 'lhs', got {kind!r}")
