"""The settings of the Bayesian optimizer: every knob of
:class:`~graspbo.bo.optimizer.BayesianOptimizer`, validated once, and their JSON form."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from graspbo.bo.acq_optimizer import AcquisitionSearch
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.learners import (
    Learner,
    PointEstimateLearner,
    SliceSamplingLearner,
)
from graspbo.bo.unscented import UnscentedTransform


@dataclass(frozen=True)
class BOSettings:
    """Every knob of :class:`BayesianOptimizer`, validated on construction (defaults stated).

    Parameters
    ----------
    n_init
        Size of the initial design (default 20), at least 1.
    hyperparameters
        ``"mcmc"`` (slice sampling, default), ``"map"`` or ``"ml2"``.
    acquisition
        ``"ei"`` (log of the sample-averaged Expected Improvement, default) or ``"ucb"``
        (optimistic bound; for ``direction="minimize"`` it is the LCB).
    beta
        Exploration weight of ``"ucb"`` (default 2.0).
    initial_design
        ``"sobol"`` (scrambled, seeded; default) or ``"lhs"``.
    n_samples
        Hyperparameter samples with ``"mcmc"`` (default 10).
    mcmc_burn_in, mcmc_sweeps
        Slice-sampling sweeps per chain at a cold start (default 10) and per relearn when the
        chains continue from their previous state (default 1).
    relearn_every
        Learn hyperparameters every k-th observation after the initial design (default 1);
        in between the last ones are reused.
    batch_strategy
        ``"constant_liar"`` (pending points get the worst observed value; default) or
        ``"kriging_believer"`` (they get the posterior mean).
    prior
        Hyperparameter priors, bounds and noise (default :class:`HyperPrior` ()).
    search
        Acquisition maximizer settings (default :class:`AcquisitionSearch` ()).
    input_noise
        Standard deviations ``(d,)`` of a Gaussian noise on the executed point, per dimension,
        in unit-cube coordinates (default None: none). When given, the acquisition is the
        unscented EI (Nogueira et al. 2016) over the unscented incumbent (see
        :meth:`BayesianOptimizer.robust_best`); it requires ``acquisition="ei"``.
    unscented_kappa
        Spread ``κ > 0`` of the unscented transform's sigma points (default 1.0).
    periodic
        Indices of the dimensions that are circles, their interval's ends the same point (an
        angle's full turn; default none): the kernel measures them by the chord (see
        :mod:`graspbo.bo.kernel`) and the acquisition's search crosses their ends.
    """

    n_init: int = 20
    hyperparameters: Literal["mcmc", "map", "ml2"] = "mcmc"
    acquisition: Literal["ei", "ucb"] = "ei"
    beta: float = 2.0
    initial_design: Literal["sobol", "lhs"] = "sobol"
    n_samples: int = 10
    mcmc_burn_in: int = 10
    mcmc_sweeps: int = 1
    relearn_every: int = 1
    batch_strategy: Literal["constant_liar", "kriging_believer"] = "constant_liar"
    prior: HyperPrior = field(default_factory=HyperPrior)
    search: AcquisitionSearch = field(default_factory=AcquisitionSearch)
    input_noise: tuple[float, ...] | None = None
    unscented_kappa: float = 1.0
    periodic: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        choices = {
            "hyperparameters": ("mcmc", "map", "ml2"),
            "acquisition": ("ei", "ucb"),
            "initial_design": ("sobol", "lhs"),
            "batch_strategy": ("constant_liar", "kriging_believer"),
        }
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        for name in ("n_init", "n_samples", "mcmc_sweeps", "relearn_every"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if self.mcmc_burn_in < 0:
            raise ValueError(f"mcmc_burn_in must be >= 0, got {self.mcmc_burn_in}")
        if not self.beta >= 0:
            raise ValueError(f"beta must be non-negative, got {self.beta}")
        if not (np.isfinite(self.unscented_kappa) and self.unscented_kappa > 0):
            raise ValueError(f"unscented_kappa must be positive, got {self.unscented_kappa}")
        if self.input_noise is not None:
            if self.acquisition != "ei":
                raise ValueError("input_noise needs acquisition='ei' (unscented EI)")
            UnscentedTransform(self.input_noise, self.unscented_kappa)  # validates the values
            # stored as a tuple of floats, so the settings stay JSON-serializable
            object.__setattr__(self, "input_noise",
                               tuple(np.asarray(self.input_noise, dtype=float).tolist()))
        indices = tuple(self.periodic)
        if any(isinstance(i, bool) or not isinstance(i, (int, np.integer)) or i < 0
               for i in indices) or len(set(indices)) != len(indices):
            raise ValueError(f"periodic must be distinct dimension indices >= 0, got "
                             f"{self.periodic!r}")
        object.__setattr__(self, "periodic", tuple(int(i) for i in indices))

    def learner(self) -> Learner:
        """The hyperparameter learner these settings describe."""
        if self.hyperparameters == "mcmc":
            return SliceSamplingLearner(n_samples=self.n_samples, burn_in=self.mcmc_burn_in,
                                        sweeps=self.mcmc_sweeps)
        return PointEstimateLearner(use_prior=self.hyperparameters == "map")

    def to_dict(self) -> dict[str, Any]:
        """JSON-serializable form (tuples become lists)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> BOSettings:
        """Inverse of :meth:`to_dict`."""
        data = dict(data)
        prior: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in data["prior"].items()
        }
        data["prior"] = HyperPrior(**prior)
        data["search"] = AcquisitionSearch(**data["search"])
        return cls(**data)


__all__ = ["BOSettings"]
