"""Hyperparameter learners: slice-sampling MCMC (default), MAP and ML-II point estimates.

A learner turns a :class:`~graspbo.bo.likelihood.MarginalLikelihood` into hyperparameter
vectors, shape ``(m, n_params)``; the acquisition averages over them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from graspbo.arrays import FloatArray
from graspbo.bo.likelihood import MarginalLikelihood
from graspbo.bo.slice_sampler import slice_sweep


def optimize_hyperparameters(
    likelihood: MarginalLikelihood,
    rng: np.random.Generator,
    *,
    use_prior: bool,
    n_starts: int,
) -> FloatArray:
    """Maximize the log likelihood (plus log prior when ``use_prior``) by multi-start L-BFGS-B.

    Starts are the prior's medians and ``n_starts - 1`` prior draws; gradients are analytic.
    Returns the best ``theta`` found, shape ``(n_params,)``.
    """
    prior = likelihood.prior
    dim = likelihood.dim
    bounds = prior.bounds(dim)

    def negative(theta: FloatArray) -> tuple[float, FloatArray]:
        value, grad = likelihood.value_and_grad(theta)
        if use_prior:
            value += prior.log_density(theta)
            grad = grad + prior.grad_log_density(theta)
        if not np.isfinite(value):
            return 1e25, np.zeros_like(theta)
        return -value, -grad

    starts = np.vstack([prior.default_theta(dim), prior.sample(dim, n_starts - 1, rng)])
    best_theta, best_value = starts[0], np.inf
    for start in starts:
        result = minimize(negative, start, jac=True, method="L-BFGS-B", bounds=bounds,
                          options={"maxiter": 200})
        if result.fun < best_value:
            best_theta, best_value = result.x, float(result.fun)
    theta: FloatArray = np.clip(best_theta, bounds[:, 0], bounds[:, 1])
    return theta


@dataclass(frozen=True)
class PointEstimateLearner:
    """ML-II (``use_prior=False``) or MAP (``use_prior=True``) estimate; one sample.

    ``n_starts`` (default 5) L-BFGS-B runs per relearn.
    """

    use_prior: bool
    n_starts: int = 5

    def __post_init__(self) -> None:
        if self.n_starts < 1:
            raise ValueError(f"n_starts must be >= 1, got {self.n_starts}")

    def learn(
        self,
        likelihood: MarginalLikelihood,
        rng: np.random.Generator,
        previous: FloatArray | None = None,
    ) -> FloatArray:
        """Return ``theta`` of shape ``(1, n_params)``; ``previous`` is not used."""
        theta = optimize_hyperparameters(likelihood, rng, use_prior=self.use_prior,
                                         n_starts=self.n_starts)
        return theta[None, :]


@dataclass(frozen=True)
class SliceSamplingLearner:
    """Posterior samples of ``theta`` from an ensemble of slice-sampling chains.

    ``n_samples`` chains (default 10) each give one sample. Without previous samples the chains
    start at the MAP estimate and run ``burn_in`` sweeps (default 10); otherwise each chain
    continues from its previous state (the posterior for slightly less data) for ``sweeps``
    sweeps (default 1). Initial interval widths are ``width`` (default 1.0, in log space).
    """

    n_samples: int = 10
    burn_in: int = 10
    sweeps: int = 1
    width: float = 1.0
    map_starts: int = 2

    def __post_init__(self) -> None:
        if self.n_samples < 1 or self.burn_in < 0 or self.sweeps < 1 or self.map_starts < 1:
            raise ValueError(
                "need n_samples >= 1, burn_in >= 0, sweeps >= 1 and map_starts >= 1, got "
                f"{self.n_samples}, {self.burn_in}, {self.sweeps}, {self.map_starts}"
            )
        if not self.width > 0:
            raise ValueError(f"width must be positive, got {self.width}")

    def learn(
        self,
        likelihood: MarginalLikelihood,
        rng: np.random.Generator,
        previous: FloatArray | None = None,
    ) -> FloatArray:
        """Return ``n_samples`` vectors ``theta``, shape ``(n_samples, n_params)``."""
        bounds = likelihood.prior.bounds(likelihood.dim)
        lower, upper = bounds[:, 0], bounds[:, 1]
        widths = np.full(lower.size, self.width)
        states, n_sweeps = self._starts(likelihood, rng, previous)
        log_p = likelihood.log_posteriors(states)
        lost = ~np.isfinite(log_p)
        if lost.any():  # a chain whose state the new data rules out restarts at the MAP
            states[lost] = optimize_hyperparameters(likelihood, rng, use_prior=True,
                                                    n_starts=self.map_starts)
            log_p[lost] = likelihood.log_posterior(states[lost][0])
        for _ in range(n_sweeps):
            states, log_p = slice_sweep(likelihood.log_posteriors, states, log_p, rng,
                                        widths=widths, lower=lower, upper=upper)
        return states

    def _starts(
        self, likelihood: MarginalLikelihood, rng: np.random.Generator,
        previous: FloatArray | None,
    ) -> tuple[FloatArray, int]:
        n_params = likelihood.prior.n_params(likelihood.dim)
        if previous is not None and previous.shape == (self.n_samples, n_params):
            return np.array(previous, dtype=float), self.sweeps
        theta = optimize_hyperparameters(likelihood, rng, use_prior=True,
                                         n_starts=self.map_starts)
        return np.tile(theta, (self.n_samples, 1)), max(self.burn_in, self.sweeps)


Learner = PointEstimateLearner | SliceSamplingLearner


def make_learner(name: str, *, n_samples: int = 10) -> Learner:
    """Learner by name: ``"mcmc"`` (slice sampling), ``"map"`` or ``"ml2"``."""
    if name == "mcmc":
        return SliceSamplingLearner(n_samples=n_samples)
    if name == "map":
        return PointEstimateLearner(use_prior=True)
    if name == "ml2":
        return PointEstimateLearner(use_prior=False)
    raise ValueError(f"hyperparameters must be 'mcmc', 'map' or 'ml2', got {name!r}")
