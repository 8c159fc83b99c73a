"""Baseline optimizers with the same ask/tell interface: uniform random and Sobol search."""

from __future__ import annotations

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.bo.base import AskTellOptimizer, Phase
from graspbo.bo.design import sobol_points

_RANDOM, _SOBOL = 1, 2


class RandomSearch(AskTellOptimizer):
    """Independent uniform points; point ``i`` depends only on ``(seed, i)``.

    Parameters
    ----------
    space
        The search space.
    seed
        Seed (default None: fresh entropy, recorded in ``seed`` and the state).
    direction
        ``"maximize"`` (default) or ``"minimize"``.
    """

    @property
    def next_phase(self) -> Phase:
        """Always ``"init"``: no model is used."""
        return "init"

    def _propose(self, q: int) -> FloatArray:
        n = self.n_observations
        return np.array([self._rng(_RANDOM, n + j).random(self.space.dim) for j in range(q)])


class SobolSearch(AskTellOptimizer):
    """Successive points of one scrambled Sobol sequence: point ``i`` is its ``i``-th point.

    Parameters as for :class:`RandomSearch`.
    """

    @property
    def next_phase(self) -> Phase:
        """Always ``"init"``: no model is used."""
        return "init"

    def _propose(self, q: int) -> FloatArray:
        return sobol_points(self.space.dim, q, self._rng(_SOBOL, 0), skip=self.n_observations)
