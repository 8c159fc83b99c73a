"""An Optuna study as a maximizing ask/tell optimizer on the unit cube, whatever its sampler."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from optuna.distributions import BaseDistribution
    from optuna.samplers import BaseSampler
    from optuna.trial import Trial


class StudyOptimizer:
    """One Optuna study over ``[0, 1]^d`` (parameters ``u0 .. u{d-1}``), maximizing.

    Parameters
    ----------
    dim : int
        Dimension of the search space.
    sampler : optuna.samplers.BaseSampler
        The study's sampler (TPE, GP, ...), seeded by the caller.
    """

    def __init__(self, dim: int, sampler: BaseSampler) -> None:
        import optuna
        from optuna.distributions import FloatDistribution

        optuna.logging.set_verbosity(optuna.logging.WARNING)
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

    def add_observations(self, u: np.ndarray, y: np.ndarray) -> None:
        """Add evaluated points ``u`` ``(n, d)`` with values ``y`` ``(n,)`` as completed trials
        that were never asked (a study's earlier data, as ``study.add_trials`` does)."""
        from optuna.trial import create_trial

        trials = [create_trial(params=dict(zip(self._names, map(float, point), strict=True)),
                               distributions=self._distributions, value=float(value))
                  for point, value in zip(np.asarray(u), np.asarray(y), strict=True)]
        self._study.add_trials(trials)
