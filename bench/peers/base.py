"""The ask/tell interface every benchmarked optimizer exposes over the unit cube [0, 1]^d.

All optimizers here maximize. ``ask()`` returns one point ``(d,)`` in the unit cube and
``tell(u, y)`` reports its value; every ask is followed by exactly one tell of the point it
returned, so an optimizer that proposes populations (CMA-ES) can hand them out one by one.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from graspbo.bo import AskTellOptimizer, BayesianOptimizer, RandomSearch, SobolSearch, Space


class UnitCubeOptimizer(Protocol):
    """A maximizing ask/tell optimizer over the unit cube."""

    def ask(self) -> np.ndarray:
        """The next point to evaluate, shape ``(d,)``, every entry in [0, 1]."""
        ...

    def tell(self, u: np.ndarray, y: float) -> None:
        """Report the value ``y`` of the point ``u`` returned by the last :meth:`ask`."""
        ...


def unit_cube(dim: int) -> Space:
    """The graspbo :class:`Space` of the unit cube of dimension ``dim``."""
    return Space.box(np.zeros(dim), np.ones(dim))


class GraspboOptimizer:
    """One of graspbo's optimizers (BO, random or Sobol search) on the unit cube.

    graspbo normalizes every space to the unit cube internally, so running it on the unit cube
    proposes exactly what it proposes on the pose space (up to the affine map).

    Parameters
    ----------
    kind : {"bo", "random", "sobol"}
        Which optimizer.
    dim : int
        Dimension of the search space.
    seed : int
        Seed of the optimizer.
    n_init : int
        Initial-design size of the Bayesian optimizer (ignored by the baselines).
    hyperparameters : {"mcmc", "ml2", "map"}
        How the Bayesian optimizer learns its GP hyperparameters.
    """

    def __init__(self, kind: str, dim: int, *, seed: int, n_init: int = 20,
                 hyperparameters: str = "mcmc") -> None:
        space = unit_cube(dim)
        self.inner: AskTellOptimizer
        if kind == "bo":
            self.inner = BayesianOptimizer(space, n_init=n_init, seed=seed,
                                           direction="maximize", hyperparameters=hyperparameters)
        elif kind == "random":
            self.inner = RandomSearch(space, seed=seed, direction="maximize")
        elif kind == "sobol":
            self.inner = SobolSearch(space, seed=seed, direction="maximize")
        else:
            raise ValueError(f"kind must be 'bo', 'random' or 'sobol', got {kind!r}")

    def ask(self) -> np.ndarray:
        """The next point of the wrapped optimizer."""
        return np.clip(self.inner.ask(), 0.0, 1.0)

    def tell(self, u: np.ndarray, y: float) -> None:
        """Tell the wrapped optimizer."""
        self.inner.tell(np.clip(u, 0.0, 1.0), float(y))
