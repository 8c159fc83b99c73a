"""Benchmark optimizers behind one ask/tell interface over the unit cube, maximizing.

graspbo's own optimizers and the third-party peers (CMA-ES from ``cma``, Optuna's TPE and
GPSampler, BoTorch's SingleTaskGP + LogEI); the peers need the ``compare`` extra
(``pip install graspbo[compare]``) and are reported as unavailable, with the missing module,
when it is absent.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

from peers.base import GraspboOptimizer, UnitCubeOptimizer, unit_cube


@dataclass(frozen=True)
class OptimizerEntry:
    """One benchmarked optimizer: its key, label, the modules it needs and its factory."""

    key: str
    label: str
    requires: tuple[str, ...]
    factory: Callable[[int, int, int], UnitCubeOptimizer]

    def missing(self) -> list[str]:
        """The required modules that are not installed."""
        return [name for name in self.requires if importlib.util.find_spec(name) is None]

    def make(self, dim: int, *, seed: int, n_init: int) -> UnitCubeOptimizer:
        """A fresh optimizer of this kind."""
        return self.factory(dim, seed, n_init)


def _cma(dim: int, seed: int, n_init: int) -> UnitCubeOptimizer:
    from peers.cmaes import CMAESOptimizer

    return CMAESOptimizer(dim, seed=seed)


def _tpe(dim: int, seed: int, n_init: int) -> UnitCubeOptimizer:
    from peers.tpe import TPEOptimizer

    return TPEOptimizer(dim, seed=seed, n_init=n_init)


def _optuna_gp(dim: int, seed: int, n_init: int) -> UnitCubeOptimizer:
    from peers.optuna_gp import OptunaGPOptimizer

    return OptunaGPOptimizer(dim, seed=seed, n_init=n_init)


def _botorch(dim: int, seed: int, n_init: int) -> UnitCubeOptimizer:
    from peers.botorch_logei import BoTorchOptimizer

    return BoTorchOptimizer(dim, seed=seed, n_init=n_init)


OPTIMIZERS: dict[str, OptimizerEntry] = {
    entry.key: entry
    for entry in (
        OptimizerEntry("bo-mcmc", "graspbo BO (MCMC)", (),
                       lambda d, s, n: GraspboOptimizer("bo", d, seed=s, n_init=n,
                                                        hyperparameters="mcmc")),
        OptimizerEntry("bo-ml2", "graspbo BO (ML-II)", (),
                       lambda d, s, n: GraspboOptimizer("bo", d, seed=s, n_init=n,
                                                        hyperparameters="ml2")),
        OptimizerEntry("random", "random search", (),
                       lambda d, s, n: GraspboOptimizer("random", d, seed=s)),
        OptimizerEntry("sobol", "Sobol search", (),
                       lambda d, s, n: GraspboOptimizer("sobol", d, seed=s)),
        OptimizerEntry("cma-es", "CMA-ES (cma)", ("cma",), _cma),
        OptimizerEntry("tpe", "TPE (Optuna)", ("optuna",), _tpe),
        OptimizerEntry("optuna-gp", "GPSampler (Optuna)", ("optuna", "torch"), _optuna_gp),
        OptimizerEntry("botorch", "BoTorch GP + LogEI", ("torch", "botorch", "gpytorch"),
                       _botorch),
    )
}

__all__ = ["OPTIMIZERS", "GraspboOptimizer", "OptimizerEntry", "UnitCubeOptimizer", "unit_cube"]
