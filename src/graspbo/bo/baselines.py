"""Baseline optimizers with the same ask/tell interface: uniform random and Sobol search."""

from __future__ import annotations

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.bo.base import CHECK_CHUNK, MAX_SCAN, AskTellOptimizer, Phase
from graspbo.bo.design import sobol_points

_RANDOM, _SOBOL = 1, 2


class RandomSearch(AskTellOptimizer):
    """Independent uniform points; point ``i`` depends only on ``(seed, i)``.

    With a feasibility predicate, point ``i`` is the first feasible draw of generator
    ``(seed, i)`` (rejection sampling).

    Parameters
    ----------
    space
        The search space.
    seed
        Seed (default None: fresh entropy, recorded in ``seed`` and the state).
    direction
        ``"maximize"`` (default) or ``"minimize"``.
    feasible, preference
        Known constraint and prior score (see :class:`AskTellOptimizer`); ``preference`` is
        unused.
    """

    def phase_after(self, n_pending: int) -> Phase:
        """Always ``"init"``: no model is used."""
        return "init"

    def _propose(self, q: int, pending: FloatArray) -> FloatArray:
        n = self.n_observations + len(pending)
        return np.array([self._draw(n + j) for j in range(q)])

    def _draw(self, i: int) -> FloatArray:
        rng = self._rng(_RANDOM, i)
        first: FloatArray = rng.random(self.space.dim)
        if self.feasible is None:
            return first
        for _ in range(MAX_SCAN // CHECK_CHUNK):
            batch = np.vstack([first[None, :], rng.random((CHECK_CHUNK - 1, self.space.dim))])
            ok = self.feasible_mask(batch)
            if ok.any():
                found: FloatArray = batch[int(np.argmax(ok))]
                return found
            first = rng.random(self.space.dim)
        return first


class SobolSearch(AskTellOptimizer):
    """Successive points of one scrambled Sobol sequence: point ``i`` is its ``i``-th point
    (its ``i``-th feasible point with a feasibility predicate).

    Parameters as for :class:`RandomSearch`.
    """

    def phase_after(self, n_pending: int) -> Phase:
        """Always ``"init"``: no model is used."""
        return "init"

    def _propose(self, q: int, pending: FloatArray) -> FloatArray:
        n = self.n_observations + len(pending)
        if self.feasible is None:
            return sobol_points(self.space.dim, q, self._rng(_SOBOL, 0), skip=n)
        return self._feasible_points(q, _SOBOL, 0, skip=n)
