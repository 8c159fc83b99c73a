"""CMA-ES (the ``cma`` package) as a one-point-at-a-time ask/tell optimizer on the unit cube."""

from __future__ import annotations

import numpy as np

#: Initial step size, as a fraction of the cube's side: a quarter spans most of the box in 2
#: sigma from the centre, the usual advice for a box-bounded problem without prior knowledge.
DEFAULT_SIGMA0 = 0.25


class CMAESOptimizer:
    """CMA-ES with its default population, bounded to [0, 1]^d by ``cma``'s bound transform.

    The strategy proposes a population of ``popsize`` points at a time (default
    ``4 + floor(3 ln d)``); they are handed out one per :meth:`ask` and told back to the
    strategy once all of them have a value. CMA-ES minimizes, so ``-y`` is told.

    Parameters
    ----------
    dim : int
        Dimension of the search space (at least 2: ``cma`` refuses one dimension).
    seed : int
        Seed, non-negative; ``cma`` treats 0 as "seed from the clock", so ``seed + 1`` is passed.
    sigma0 : float
        Initial step size in unit-cube lengths, default :data:`DEFAULT_SIGMA0`.
    """

    def __init__(self, dim: int, *, seed: int, sigma0: float = DEFAULT_SIGMA0) -> None:
        import cma

        if seed < 0:
            raise ValueError(f"seed must be non-negative, got {seed}")
        options = {"bounds": [0.0, 1.0], "seed": int(seed) + 1, "verbose": -9}
        self._strategy = cma.CMAEvolutionStrategy(np.full(dim, 0.5), sigma0, options)
        self._population: list[np.ndarray] = []
        self._values: list[float] = []
        self._next = 0

    def ask(self) -> np.ndarray:
        """The next member of the current population (a new population when all were told)."""
        if self._next == len(self._population):
            self._population = [np.asarray(u, dtype=float) for u in self._strategy.ask()]
            self._values = []
            self._next = 0
        u = self._population[self._next]
        self._next += 1
        return np.clip(u, 0.0, 1.0)

    def tell(self, u: np.ndarray, y: float) -> None:
        """Record ``y`` for the last asked member; update the strategy after a full population."""
        if len(self._values) >= self._next:
            raise RuntimeError("tell without a preceding ask")
        self._values.append(-float(y))
        if len(self._values) == len(self._population):
            self._strategy.tell(self._population, self._values)
