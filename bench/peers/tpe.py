"""Optuna's TPE sampler as an ask/tell optimizer on the unit cube."""

from __future__ import annotations

from peers.optuna_study import StudyOptimizer


class TPEOptimizer(StudyOptimizer):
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

        super().__init__(dim, optuna.samplers.TPESampler(seed=seed, n_startup_trials=n_init,
                                                         multivariate=True))
