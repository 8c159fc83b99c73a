"""Optuna's GP sampler (``optuna.samplers.GPSampler``) as an ask/tell optimizer on the unit cube."""

from __future__ import annotations

from peers.optuna_study import StudyOptimizer


class OptunaGPOptimizer(StudyOptimizer):
    """Optuna's Gaussian-process Bayesian optimization, maximizing, with its defaults.

    The sampler Optuna users switch to for a continuous problem of a few dimensions: a GP fitted
    by maximum a posteriori, log-EI maximized by Optuna's own search (its torch backend). The
    first ``n_init`` trials are its independent (uniform) start-up samples; every other
    setting is ``GPSampler``'s default (``deterministic_objective=False``: a noise variance is
    fitted).

    Parameters
    ----------
    dim : int
        Dimension of the search space.
    seed : int
        Seed of the sampler.
    n_init : int
        Start-up trials before the GP takes over, default 20 (as graspbo's initial design;
        Optuna's default is 10).
    """

    def __init__(self, dim: int, *, seed: int, n_init: int = 20) -> None:
        import optuna

        super().__init__(dim, optuna.samplers.GPSampler(seed=seed, n_startup_trials=n_init))
