"""How much of a run's y each parameter explains: fANOVA-style variance shares of a GP.

A Gaussian process of :mod:`graspbo.bo` (Matérn 5/2 ARD, hyperparameters at their MAP
estimate) is fitted to the run's trials, on the box the trials span (each parameter scaled to
[0, 1] by its smallest and largest value). Its posterior mean ``m`` stands for the objective;
with every parameter uniform on the box, the main effect of parameter ``i`` is
``f_i(t) = E[m(x) | x_i = t]`` and its share of the variance is ``Var f_i / Var m``
(Hooker's functional ANOVA, as fANOVA reports it). The shares of an additive function sum to
1; what they leave is the parameters' interactions. Expectations are taken over a scrambled
Sobol sample and a midpoint grid of ``t``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from graspbo.arrays import FloatArray
from graspbo.bo.gp import GaussianProcess
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.learners import optimize_hyperparameters
from graspbo.bo.likelihood import MarginalLikelihood

#: Most trials the GP is fitted to (evenly spread over the run): its cost grows as n³.
MAX_POINTS = 200

#: Points of the Sobol sample the expectations are taken over (a power of 2).
SAMPLES = 256

#: Values of each parameter its main effect is evaluated at (a midpoint grid of [0, 1]).
GRID = 16

#: Standard deviation of y below which y is taken as constant: nothing to explain.
CONSTANT_Y = 1e-12


@dataclass(frozen=True)
class Importance:
    """Each parameter's share of the variance of y, as the GP of the trials sees it.

    Attributes
    ----------
    names : tuple of str
        The parameters, in x's order.
    shares : tuple of float
        The variance share of each parameter's main effect, in [0, 1].
    interactions : float
        What the main effects leave of the variance (``1 - sum(shares)``, at least 0).
    n_trials : int
        Trials the GP was fitted to.
    """

    names: tuple[str, ...]
    shares: tuple[float, ...]
    interactions: float
    n_trials: int

    def as_dict(self) -> dict[str, object]:
        """JSON-ready form: ``parameters`` (``name``, ``share``), ``interactions``,
        ``n_trials``."""
        return {"parameters": [{"name": n, "share": s}
                               for n, s in zip(self.names, self.shares, strict=True)],
                "interactions": self.interactions, "n_trials": self.n_trials}


def _unit(x: FloatArray) -> FloatArray:
    """``x`` scaled to [0, 1] per column by its range; a constant column becomes 0.5."""
    low, high = x.min(axis=0), x.max(axis=0)
    width = np.where(high > low, high - low, 1.0)
    unit: FloatArray = np.where(high > low, (x - low) / width, 0.5)
    return unit


def _fit(u: FloatArray, z: FloatArray, rng: np.random.Generator) -> GaussianProcess:
    """The GP of standardized ``z`` at ``u``, its hyperparameters at their MAP estimate."""
    prior = HyperPrior()
    theta = optimize_hyperparameters(MarginalLikelihood(u, z, prior), rng, use_prior=True,
                                     n_starts=3)
    return GaussianProcess(u, z, theta[None, :], prior)


def variance_shares(x: FloatArray, y: FloatArray, names: tuple[str, ...], *,
                    seed: int = 0) -> Importance:
    """The variance share of each parameter of the trials ``x`` (rows) scored ``y``.

    Parameters
    ----------
    x : array, shape (n, d)
        The trials' parameters.
    y : array, shape (n,)
        Their outcomes.
    names : tuple of str
        The ``d`` parameters' names.
    seed : int
        Seed of the hyperparameter search's starts and of the Sobol sample.

    Raises
    ------
    ValueError
        Fewer than two trials, or shapes that do not match ``names``.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float).reshape(-1)
    if x.ndim != 2 or x.shape != (y.size, len(names)) or y.size < 2:
        raise ValueError(f"need at least two trials of {len(names)} parameters, got x of "
                         f"shape {x.shape} and {y.size} outcomes")
    keep = np.unique(np.linspace(0, y.size - 1, min(y.size, MAX_POINTS)).round().astype(int))
    x, y = x[keep], y[keep]
    d = len(names)
    if float(np.std(y)) < CONSTANT_Y:
        return Importance(names, (0.0,) * d, 0.0, y.size)
    rng = np.random.default_rng(seed)
    gp = _fit(_unit(x), (y - y.mean()) / np.std(y), rng)
    base = qmc.Sobol(d, scramble=True, seed=rng).random(SAMPLES)
    total = float(np.var(gp.predict(base).mean[0]))
    if total <= 0.0:
        return Importance(names, (0.0,) * d, 0.0, y.size)
    grid = (np.arange(GRID) + 0.5) / GRID
    shares = []
    for i in range(d):
        points = np.repeat(base[None, :, :], GRID, axis=0)
        points[:, :, i] = grid[:, None]
        effect = gp.predict(points.reshape(-1, d)).mean[0].reshape(GRID, SAMPLES).mean(axis=1)
        shares.append(min(float(np.var(effect)) / total, 1.0))
    return Importance(names, tuple(shares), max(0.0, 1.0 - sum(shares)), y.size)


__all__ = ["GRID", "MAX_POINTS", "SAMPLES", "Importance", "variance_shares"]
