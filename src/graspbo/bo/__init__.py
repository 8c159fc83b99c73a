"""Bayesian optimization engine, pure numpy/scipy (never imports a simulator).

Typical use::

    from graspbo.bo import BayesianOptimizer, Space

    space = Space.box([-5.0, 0.0], [10.0, 15.0], names=["a", "b"])
    opt = BayesianOptimizer(space, n_init=20, seed=0, direction="minimize")
    for _ in range(70):
        x = opt.ask()
        opt.tell(x, f(x))
    x_best, y_best = opt.best
"""

from graspbo.bo.acq_optimizer import AcquisitionSearch
from graspbo.bo.acquisition import LogExpectedImprovement, UpperConfidenceBound
from graspbo.bo.base import AskTellOptimizer, NoObservationsError
from graspbo.bo.baselines import RandomSearch, SobolSearch
from graspbo.bo.gp import GaussianProcess, GPFitError, GPFitWarning, Posterior
from graspbo.bo.hyperparameters import Hyperparameters, HyperPrior
from graspbo.bo.optimizer import BayesianOptimizer
from graspbo.bo.settings import BOSettings
from graspbo.bo.space import Space

__all__ = [
    "AcquisitionSearch",
    "AskTellOptimizer",
    "BOSettings",
    "BayesianOptimizer",
    "GPFitError",
    "GPFitWarning",
    "GaussianProcess",
    "HyperPrior",
    "Hyperparameters",
    "LogExpectedImprovement",
    "NoObservationsError",
    "Posterior",
    "RandomSearch",
    "SobolSearch",
    "Space",
    "UpperConfidenceBound",
]
