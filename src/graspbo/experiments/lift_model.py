"""The lift model behind the fitted Q_m weights, and the held-out scores it is judged by.

The paper notes that its metric weights "can also be optimized by other methods making Q_m more
robust". Here a lift of a force-closure grasp of object ``o`` is modelled as

    P(lift) = sigmoid(a_o + b Q_m(w)),  Q_m(w) = w1 Q_iso + w2 Q_eps + w3 Q_v + w4 Q_uni + w5 Q_sup,

over the paper's four metrics and the gravity support ``sup`` (:mod:`graspbo.grasp.metrics`:
the weight the grasp holds per unit of grip force, which a lift tests and none of the four
measures), with ``w`` on the simplex (a softmax of free parameters), one intercept ``a_o`` per
object and a slope ``b >= 0``, fitted by maximizing the Bernoulli likelihood with a small L2
penalty on the free parameters and on ``b``. Only force-closure grasps enter (the data:
:mod:`graspbo.experiments.lift_data`).

Why one intercept per object: the weights are used to rank the grasps of one object within an
optimization, and objects differ both in how often their grasps lift and in the typical values
of their metrics (a flat brick has a large wrench-space volume and lifts less often than a can).
With a single intercept the fit would learn which object a grasp belongs to, not which grasp of
an object lifts (Simpson's paradox). For the same reason the AUC is taken within objects: the
probability that, of a lift and a drop of the same object, the lift has the higher ``Q_m``.
The slope is held non-negative because the weights define a quality to maximize; where the data
favour no weighting (every metric predicts drops, or nothing), the fit ends at ``b = 0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

#: Weight of the L2 penalty on the softmax parameters and the slope ``b``.
DEFAULT_PENALTY = 1e-2
#: Probabilities are clipped this far from 0 and 1 in the log-loss.
_EPS = 1e-12


@dataclass(frozen=True)
class LiftModel:
    """``P(lift) = sigmoid(intercepts[o] + slope * Q_m(weights))`` for a grasp of object ``o``.

    ``intercepts[o]`` is NaN for an object the model was fitted without outcomes of; for it, and
    for any index past the tuple, ``default_intercept`` (the outcome-weighted mean of the fitted
    intercepts) stands in.
    """

    weights: tuple[float, ...]
    intercepts: tuple[float, ...]
    slope: float
    default_intercept: float

    def probability(self, features: np.ndarray, objects: np.ndarray) -> np.ndarray:
        """P(lift) of each row of ``features`` (one column per weight), the grasp of object
        ``objects[i]`` (an index; one without an intercept gets ``default_intercept``)."""
        quality = np.asarray(features, dtype=float) @ np.asarray(self.weights)
        known = np.append(np.asarray(self.intercepts, dtype=float), np.nan)
        index = np.asarray(objects, dtype=int)
        intercept = known[np.where(index < known.size - 1, index, -1)]
        intercept = np.where(np.isfinite(intercept), intercept, self.default_intercept)
        return np.asarray(special.expit(intercept + self.slope * quality))

    @property
    def favours_weights(self) -> bool:
        """Whether the data favour the weights at all: a positive slope. At ``slope = 0`` the
        weights do not change the likelihood and say nothing."""
        return self.slope > 0.0


def _softmax(theta: np.ndarray) -> np.ndarray:
    e = np.exp(theta - theta.max())
    return np.asarray(e / e.sum())


def fit_lift_model(features: np.ndarray, success: np.ndarray, objects: np.ndarray, *,
                   n_objects: int | None = None, weights: Sequence[float] | None = None,
                   penalty: float = DEFAULT_PENALTY) -> LiftModel:
    """Maximum penalized-likelihood lift model (module docstring).

    Parameters
    ----------
    features : ndarray of shape (n, m)
        The normalized metrics of each lifted grasp
        (:attr:`graspbo.experiments.lift_data.LiftOutcomes.terms`).
    success : ndarray of shape (n,)
        Lift outcomes.
    objects : ndarray of shape (n,)
        The object of each outcome, an index ``0 .. n_objects - 1``.
    n_objects : int or None
        How many intercepts (default ``max(objects) + 1``); an object without outcomes gets a
        NaN intercept (see :class:`LiftModel`).
    weights : sequence of m floats or None
        Fixed weights (only the intercepts and ``b`` are fitted), or ``None`` to fit the weights
        too.
    penalty : float
        Weight of the L2 penalty on the softmax parameters and on ``b``.

    Returns
    -------
    LiftModel
        The best of several starts (one near each corner of the simplex and its centre).
    """
    x = np.asarray(features, dtype=float)
    y = np.asarray(success, dtype=float)
    index = np.asarray(objects, dtype=int)
    count = int(index.max()) + 1 if n_objects is None else int(n_objects)
    fixed = None if weights is None else np.asarray(weights, dtype=float)
    free = x.shape[1] if fixed is None else 0

    def objective(params: np.ndarray) -> tuple[float, np.ndarray]:
        a, b, theta = params[:count], params[count], params[count + 1:]
        w = _softmax(theta) if fixed is None else fixed
        quality = x @ w
        z = a[index] + b * quality
        value = float(np.sum(np.logaddexp(0.0, z) - y * z))
        value += penalty * float(b * b + theta @ theta)
        residual = special.expit(z) - y
        grad = np.empty_like(params)
        grad[:count] = np.bincount(index, weights=residual, minlength=count)
        grad[count] = residual @ quality + 2.0 * penalty * b
        if fixed is None:
            g = b * (x.T @ residual)
            grad[count + 1:] = w * (g - w @ g) + 2.0 * penalty * theta
        return value, grad

    starts = [np.zeros(free)]
    if free:
        starts += [3.0 * np.eye(free)[k] for k in range(free)]
    bounds = [(None, None)] * count + [(0.0, None)] + [(None, None)] * free
    best = None
    for theta in starts:
        result = optimize.minimize(objective, np.concatenate([np.zeros(count), [1.0], theta]),
                                   jac=True, method="L-BFGS-B", bounds=bounds)
        if best is None or result.fun < best.fun:
            best = result
    assert best is not None
    chosen = _softmax(best.x[count + 1:]) if fixed is None else fixed
    sizes = np.bincount(index, minlength=count)
    intercepts = np.where(sizes > 0, best.x[:count], np.nan)
    default = float(sizes[sizes > 0] @ intercepts[sizes > 0] / sizes.sum())
    return LiftModel(tuple(float(v) for v in chosen), tuple(float(a) for a in intercepts),
                     max(float(best.x[count]), 0.0), default)


def log_loss(probability: np.ndarray, success: np.ndarray,
             weights: np.ndarray | None = None) -> float:
    """Mean negative log-likelihood of ``success`` under ``probability``.

    ``weights`` (default all 1) counts each outcome that many times (a bootstrap resample).
    """
    p = np.clip(np.asarray(probability, dtype=float), _EPS, 1.0 - _EPS)
    y = np.asarray(success, dtype=bool)
    return float(np.average(-np.where(y, np.log(p), np.log1p(-p)), weights=weights))


def auc(scores: np.ndarray, success: np.ndarray, weights: np.ndarray | None = None,
        strata: np.ndarray | None = None) -> float:
    """Area under the ROC curve: P(score of a lift > score of a drop), ties counting half.

    The Mann-Whitney U statistic over ``n_lifts * n_drops``, from the drops' weight below and
    at each distinct score; ``weights`` (default all 1) counts each outcome that many times.
    With ``strata`` (one label per outcome: its object, or its object and fold) only pairs of a
    lift and a drop of the same stratum count: the pair-weighted mean of the per-stratum AUCs,
    blind to any per-stratum shift of the scores. ``nan`` when no pair is left.
    """
    y = np.asarray(success, dtype=bool)
    w = np.ones(y.size) if weights is None else np.asarray(weights, dtype=float)
    x = np.asarray(scores, dtype=float)
    labels = np.zeros(y.size, dtype=int) if strata is None else np.asarray(strata)
    wins = pairs = 0.0
    for label in np.unique(labels):
        mine = labels == label
        inverse = np.unique(x[mine], return_inverse=True)[1]
        lifts = np.bincount(inverse, weights=(w * y)[mine])
        drops = np.bincount(inverse, weights=(w * ~y)[mine])
        below = np.cumsum(drops) - drops
        wins += float(lifts @ (below + 0.5 * drops))
        pairs += float(lifts.sum() * drops.sum())
    return wins / pairs if pairs > 0.0 else float("nan")


def grouped_folds(groups: np.ndarray, folds: int, seed: int = 0) -> np.ndarray:
    """The fold (``0 .. folds - 1``) of each outcome; all outcomes of a group share one.

    Groups are taken in a random order, largest first, each to the fold holding the fewest
    outcomes so far, so the folds are about equally large.

    Raises
    ------
    ValueError
        When there are fewer groups than folds, or fewer than two folds.
    """
    groups = np.asarray(groups)
    labels, sizes = np.unique(groups, return_counts=True)
    if folds < 2 or labels.size < folds:
        raise ValueError(f"need at least 2 folds and one grasp per fold; got {folds} folds "
                         f"for {labels.size} grasps")
    rng = np.random.default_rng(seed)
    order = rng.permutation(labels.size)
    order = order[np.argsort(-sizes[order], kind="stable")]
    load = np.zeros(folds, dtype=int)
    fold_of_label = np.empty(labels.size, dtype=int)
    for k in order:
        target = int(np.argmin(load))
        fold_of_label[k] = target
        load[target] += sizes[k]
    return fold_of_label[np.searchsorted(labels, groups)]


__all__ = [
    "DEFAULT_PENALTY",
    "LiftModel",
    "auc",
    "fit_lift_model",
    "grouped_folds",
    "log_loss",
]
