"""Optuna's TPE sampler as an ask/tell optimizer on the unit cube."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from optuna.distributions import BaseDistribution
    from optuna.trial import Trial


class TPEOptimizer:
    """Optuna's Tree-structured Parzen Estimator, multivariate, maximizing.

    The first ``n_init`` trials are Optuna's independent uniform start-up samples, the rest
    TPE proposals; ``multivariate=True`` models the parameters jointly (Optuna's recommended
    setting for continuous problems, usually better than the independent default).

    Parameters
    ----------
    dim : int
        Dimension of the search space.
    seed : int
        Seed of the sampler.
    n_init : int
        Start-up trials before TPE takes over, default 20 (as graspbo's initial design).
    """

    def __init__(self, dim: int, *, seed: int, n_init: int = 20) -> None:
        import optuna
        from optuna.distributions import FloatDistribution

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=n_init,
                                             multivariate=True)
        self._study = optuna.create_study(direction="maximize", sampler=sampler)
        self._names = [f"u{i}" for i in range(dim)]
        self._distributions: dict[str, BaseDistribution] = {
            name: FloatDistribution(0.0, 1.0) for name in self._names}
        self._trial: Trial | None = None

    def ask(self) -> np.ndarray:
        """Start a trial and return its parameters."""
        trial = self._study.ask(self._distributions)
        self._trial = trial
        return np.array([trial.params[name] for name in self._names])

    def tell(self, u: np.ndarray, y: float) -> None:
        """Complete the open trial with ``y``."""
        if self._trial is None:
            raise RuntimeError("tell without a preceding ask")
        self._study.tell(self._trial, float(y))
        self._trial = None
