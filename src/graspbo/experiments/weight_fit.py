"""Q_m weights learned from lift outcomes, with held-out validation (``graspbo fit-weights``).

The paper notes that its metric weights "can also be optimized by other methods making Q_m more
robust". Here a lift of a force-closure grasp is modelled as

    P(lift) = sigmoid(a + b Q_m(w)),    Q_m(w) = w1 Q_iso + w2 Q_eps + w3 Q_v + w4 Q_uni,

with ``w`` on the simplex (a softmax of free parameters), ``a`` and ``b`` fitted by maximizing
the Bernoulli likelihood with a small L2 penalty on the free parameters. A grasp without force
closure has ``Q_m = 0`` whatever the weights, so only force-closure grasps enter.

The data are the lift tests a run store already holds: a campaign's lift runs
(``<run>/lift-real``, ``<run>/lift-touching``) and robustness checks (``<run>/robustness``),
each lift naming the trial of the parent run it lifted (whose components hold the normalized
metrics). Validation is k-fold cross-validation grouped by the lifted grasp (the repeated
attempts of one grasp are never on both sides of a split); the held-out log-loss and AUC of the
fitted weights are compared with each single-metric weighting (its own ``a``, ``b`` fitted on the
same training folds), with a bootstrap interval over grasps of each difference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

from graspbo.choices import METRIC_NAMES
from graspbo.experiments.intervals import Interval
from graspbo.experiments.tasks import LIFT_REAL, LIFT_TRIALS
from graspbo.objective import records_force_closure
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunStore

#: Child runs whose trials are lift outcomes of a trial of their parent run.
LIFT_RUN_SUFFIXES = (LIFT_REAL, LIFT_TRIALS, ROBUSTNESS_RUN)
#: Fewest force-closure lift outcomes a fit accepts.
MIN_OUTCOMES = 20
#: Weight of the L2 penalty on the softmax parameters and the slope ``b``.
DEFAULT_PENALTY = 1e-2
#: Probabilities are clipped this far from 0 and 1 in the log-loss.
_EPS = 1e-12


class InsufficientDataError(ValueError):
    """Too few lift outcomes (or only lifts, or only drops) to fit and validate weights."""


@dataclass(frozen=True)
class LiftOutcomes:
    """Lift outcomes of force-closure grasps, one row per lift attempt.

    Attributes
    ----------
    features : ndarray of shape (n, 4)
        The lifted grasp's normalized ``iso``, ``eps``, ``vol``, ``uni``.
    success : ndarray of shape (n,), bool
        Whether the attempt lifted the object.
    groups : ndarray of shape (n,), int
        Which grasp was lifted (one id per parent run and trial).
    excluded : int
        Lift outcomes left out: their grasp had no force closure, or its trial is not stored.
    """

    features: np.ndarray
    success: np.ndarray
    groups: np.ndarray
    excluded: int = 0

    @property
    def n_grasps(self) -> int:
        """Distinct grasps lifted."""
        return int(np.unique(self.groups).size)


def lift_outcomes(store: RunStore) -> LiftOutcomes:
    """Every lift outcome of a force-closure grasp in ``store`` (module docstring).

    Parameters
    ----------
    store : RunStore
        The store holding optimization runs and their lift and robustness child runs.
    """
    parents: dict[str, dict[int, dict]] = {}
    names = {run.name for run in store.list_runs()}
    rows: list[list[float]] = []
    success: list[bool] = []
    groups: list[int] = []
    group_ids: dict[tuple[str, int], int] = {}
    excluded = 0
    for name in sorted(names):
        parent, _, suffix = name.rpartition("/")
        if suffix not in LIFT_RUN_SUFFIXES or parent not in names:
            continue
        if parent not in parents:
            parents[parent] = {t.index: t.components for t in store.trials(parent)}
        for lift in store.trials(name):
            index = int(lift.components["trial"])
            lifted = parents[parent].get(index)
            if lifted is None or not records_force_closure(lifted):
                excluded += 1
                continue
            rows.append([float(lifted[metric]) for metric in METRIC_NAMES])
            success.append(bool(lift.components["success"]))
            groups.append(group_ids.setdefault((parent, index), len(group_ids)))
    return LiftOutcomes(np.asarray(rows, dtype=float).reshape(-1, len(METRIC_NAMES)),
                        np.asarray(success, dtype=bool), np.asarray(groups, dtype=int),
                        excluded)


@dataclass(frozen=True)
class LiftModel:
    """``P(lift) = sigmoid(intercept + slope * Q_m(weights))``."""

    weights: tuple[float, float, float, float]
    intercept: float
    slope: float

    def probability(self, features: np.ndarray) -> np.ndarray:
        """P(lift) of each row of ``features`` (shape ``(n, 4)``)."""
        quality = np.asarray(features, dtype=float) @ np.asarray(self.weights)
        return np.asarray(special.expit(self.intercept + self.slope * quality))


def _softmax(theta: np.ndarray) -> np.ndarray:
    e = np.exp(theta - theta.max())
    return np.asarray(e / e.sum())


def fit_lift_model(features: np.ndarray, success: np.ndarray, *,
                   weights: Sequence[float] | None = None,
                   penalty: float = DEFAULT_PENALTY) -> LiftModel:
    """Maximum penalized-likelihood lift model.

    Parameters
    ----------
    features : ndarray of shape (n, 4)
        Normalized ``iso``, ``eps``, ``vol``, ``uni`` of each lifted grasp.
    success : ndarray of shape (n,)
        Lift outcomes.
    weights : sequence of 4 floats or None
        Fixed weights (only ``a`` and ``b`` are fitted), or ``None`` to fit the weights too.
    penalty : float
        Weight of the L2 penalty on the softmax parameters and on ``b``.

    Returns
    -------
    LiftModel
        The best of several starts (one near each corner of the simplex and its centre).
    """
    x = np.asarray(features, dtype=float)
    y = np.asarray(success, dtype=float)
    fixed = None if weights is None else np.asarray(weights, dtype=float)

    def objective(params: np.ndarray) -> tuple[float, np.ndarray]:
        a, b = params[0], params[1]
        theta = params[2:]
        w = _softmax(theta) if fixed is None else fixed
        quality = x @ w
        z = a + b * quality
        value = float(np.sum(np.logaddexp(0.0, z) - y * z))
        value += penalty * float(b * b + theta @ theta)
        residual = special.expit(z) - y
        grad = np.empty_like(params)
        grad[0] = residual.sum()
        grad[1] = residual @ quality + 2.0 * penalty * b
        if fixed is None:
            g = b * (x.T @ residual)
            grad[2:] = w * (g - w @ g) + 2.0 * penalty * theta
        return value, grad

    free = len(METRIC_NAMES) if fixed is None else 0
    starts = [np.zeros(free)]
    if free:
        starts += [3.0 * np.eye(free)[k] for k in range(free)]
    best = None
    for theta in starts:
        result = optimize.minimize(objective, np.concatenate([[0.0, 1.0], theta]), jac=True,
                                   method="BFGS")
        if best is None or result.fun < best.fun:
            best = result
    assert best is not None
    chosen = _softmax(best.x[2:]) if fixed is None else fixed
    w1, w2, w3, w4 = (float(v) for v in chosen)
    return LiftModel((w1, w2, w3, w4), float(best.x[0]), float(best.x[1]))


def log_loss(probability: np.ndarray, success: np.ndarray,
             weights: np.ndarray | None = None) -> float:
    """Mean negative log-likelihood of ``success`` under ``probability``.

    ``weights`` (default all 1) counts each outcome that many times (a bootstrap resample).
    """
    p = np.clip(np.asarray(probability, dtype=float), _EPS, 1.0 - _EPS)
    y = np.asarray(success, dtype=bool)
    return float(np.average(-np.where(y, np.log(p), np.log1p(-p)), weights=weights))


def auc(scores: np.ndarray, success: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Area under the ROC curve: P(score of a lift > score of a drop), ties counting half.

    The Mann-Whitney U statistic over ``n_lifts * n_drops``, from the drops' weight below and
    at each distinct score; ``weights`` (default all 1) counts each outcome that many times.
    ``nan`` when ``success`` holds one class only.
    """
    y = np.asarray(success, dtype=bool)
    w = np.ones(y.size) if weights is None else np.asarray(weights, dtype=float)
    inverse = np.unique(np.asarray(scores, dtype=float), return_inverse=True)[1]
    lifts = np.bincount(inverse, weights=w * y)
    drops = np.bincount(inverse, weights=w * ~y)
    pairs = lifts.sum() * drops.sum()
    if pairs == 0.0:
        return float("nan")
    below = np.cumsum(drops) - drops
    return float(lifts @ (below + 0.5 * drops) / pairs)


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


@dataclass(frozen=True)
class ModelScore:
    """One weighting's model fitted on all outcomes and its held-out scores.

    Attributes
    ----------
    name : str
        ``"fitted"`` or the single metric's name.
    model : LiftModel
        Fitted on all outcomes (the weights to use).
    log_loss, auc : float
        Of the out-of-fold predictions pooled over the folds (each fold's predictions come
        from a model fitted on the other folds).
    delta_log_loss, delta_auc : Interval or None
        The fitted model's score minus this one's with its bootstrap interval; ``None`` for the
        fitted model itself.
    """

    name: str
    model: LiftModel
    log_loss: float
    auc: float
    delta_log_loss: Interval | None = None
    delta_auc: Interval | None = None


@dataclass(frozen=True)
class WeightFit:
    """The fitted weights against every single-metric weighting, validated held-out."""

    fitted: ModelScore
    singles: tuple[ModelScore, ...]
    n_outcomes: int
    n_grasps: int
    n_lifts: int
    folds: int
    excluded: int

    def weights_line(self) -> str:
        """The fitted weights as ``"w1,w2,w3,w4"`` (4 decimals, summing to exactly 1)."""
        return format_weights(self.fitted.model.weights)


def format_weights(weights: Sequence[float]) -> str:
    """``"w1,w2,w3,w4"`` rounded to 4 decimals, the largest adjusted so they sum to 1."""
    rounded = np.round(np.asarray(weights, dtype=float) * 1e4).astype(int)
    rounded[int(np.argmax(rounded))] += 10_000 - int(rounded.sum())
    return ",".join(f"{int(v) // 10_000}.{int(v) % 10_000:04d}" for v in rounded)


def _bootstrap(groups: np.ndarray, success: np.ndarray, fitted: np.ndarray,
               others: dict[str, np.ndarray], replicates: int,
               rng: np.random.Generator) -> dict[str, tuple[Interval, Interval]]:
    """Intervals of the fitted model's log-loss and AUC minus each other model's, from the
    same ``replicates`` resamples of the grasps (each grasp counted as often as it is drawn,
    all its outcomes with it)."""
    _, group_index = np.unique(groups, return_inverse=True)
    n_groups = int(group_index.max()) + 1
    counts = rng.multinomial(n_groups, np.full(n_groups, 1.0 / n_groups), size=replicates)
    draws: dict[str, tuple[list[float], list[float]]] = {name: ([], []) for name in others}
    for weights in counts[:, group_index].astype(float):
        base = log_loss(fitted, success, weights), auc(fitted, success, weights)
        for name, other in others.items():
            draws[name][0].append(base[0] - log_loss(other, success, weights))
            draws[name][1].append(base[1] - auc(other, success, weights))

    def interval(estimate: float, values: list[float]) -> Interval:
        low, high = np.nanpercentile(values, [2.5, 97.5])
        return Interval(estimate, float(low), float(high))

    intervals = {}
    for name, other in others.items():
        losses, aucs = draws[name]
        intervals[name] = (
            interval(log_loss(fitted, success) - log_loss(other, success), losses),
            interval(auc(fitted, success) - auc(other, success), aucs))
    return intervals


def fit_weights(outcomes: LiftOutcomes, *, folds: int = 5, seed: int = 0,
                replicates: int = 1000, penalty: float = DEFAULT_PENALTY) -> WeightFit:
    """Fit Q_m weights to ``outcomes`` and validate them by grouped cross-validation.

    Parameters
    ----------
    outcomes : LiftOutcomes
        Lift outcomes of force-closure grasps.
    folds : int
        Folds of the cross-validation (grouped by grasp).
    seed : int
        Seed of the fold assignment and the bootstrap.
    replicates : int
        Bootstrap replicates (grasps resampled) of the intervals of the differences.
    penalty : float
        Weight of the L2 penalty (:func:`fit_lift_model`).

    Raises
    ------
    InsufficientDataError
        Fewer than :data:`MIN_OUTCOMES` outcomes, only one class, or fewer grasps than folds.
    """
    x, y, groups = outcomes.features, outcomes.success, outcomes.groups
    if y.size < MIN_OUTCOMES:
        raise InsufficientDataError(f"{y.size} lift outcomes of force-closure grasps; "
                                    f"fitting weights needs at least {MIN_OUTCOMES}")
    if y.all() or not y.any():
        raise InsufficientDataError(f"all {y.size} lift outcomes are "
                                    f"{'lifts' if y.all() else 'drops'}; fitting weights "
                                    "needs both")
    try:
        fold = grouped_folds(groups, folds, seed)
    except ValueError as error:
        raise InsufficientDataError(str(error)) from None
    candidates: dict[str, tuple[float, ...] | None] = {"fitted": None}
    for k, metric in enumerate(METRIC_NAMES):
        candidates[metric] = tuple(float(i == k) for i in range(len(METRIC_NAMES)))
    held_out = {name: np.empty(y.size) for name in candidates}
    for k in range(folds):
        train, test = fold != k, fold == k
        for name, weights in candidates.items():
            model = fit_lift_model(x[train], y[train], weights=weights, penalty=penalty)
            held_out[name][test] = model.probability(x[test])
    p = held_out.pop("fitted")
    deltas = _bootstrap(groups, y, p, held_out, replicates, np.random.default_rng(seed))
    scores = [ModelScore("fitted", fit_lift_model(x, y, penalty=penalty), log_loss(p, y),
                         auc(p, y))]
    for name, q in held_out.items():
        model = fit_lift_model(x, y, weights=candidates[name], penalty=penalty)
        scores.append(ModelScore(name, model, log_loss(q, y), auc(q, y), *deltas[name]))
    return WeightFit(scores[0], tuple(scores[1:]), int(y.size), outcomes.n_grasps,
                     int(y.sum()), folds, outcomes.excluded)


__all__ = [
    "DEFAULT_PENALTY",
    "LIFT_RUN_SUFFIXES",
    "MIN_OUTCOMES",
    "InsufficientDataError",
    "LiftModel",
    "LiftOutcomes",
    "ModelScore",
    "WeightFit",
    "auc",
    "fit_lift_model",
    "fit_weights",
    "format_weights",
    "grouped_folds",
    "lift_outcomes",
    "log_loss",
]
