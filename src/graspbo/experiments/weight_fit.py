"""Q_m weights learned from lift outcomes, with held-out validation (``graspbo fit-weights``).

The paper notes that its metric weights "can also be optimized by other methods making Q_m more
robust". Here a lift of a force-closure grasp of object ``o`` is modelled as

    P(lift) = sigmoid(a_o + b Q_m(w)),  Q_m(w) = w1 Q_iso + w2 Q_eps + w3 Q_v + w4 Q_uni + w5 Q_sup,

over the paper's four metrics and the gravity support ``sup`` (:mod:`graspbo.grasp.metrics`:
the weight the grasp holds per unit of grip force, which a lift tests and none of the four
measures), with ``w`` on the simplex (a softmax of free parameters), one intercept ``a_o`` per
object and a slope ``b >= 0``, fitted by maximizing the Bernoulli likelihood with a small L2
penalty on the free parameters and on ``b``. A grasp without force closure has ``Q_m = 0``
whatever the weights, so only force-closure grasps enter. A store whose grasps were scored
before ``sup`` was recorded is fitted over the four metrics alone (:attr:`LiftOutcomes.terms`).

Why one intercept per object: the weights are used to rank the grasps of one object within an
optimization, and objects differ both in how often their grasps lift and in the typical values
of their metrics (a flat brick has a large wrench-space volume and lifts less often than a can).
With a single intercept the fit would learn which object a grasp belongs to, not which grasp of
an object lifts (Simpson's paradox). For the same reason the AUC is taken within objects: the
probability that, of a lift and a drop of the same object, the lift has the higher ``Q_m``.
The slope is held non-negative because the weights define a quality to maximize; where the data
favour no weighting (every metric predicts drops, or nothing), the fit ends at ``b = 0``.

The data are the lift tests a run store already holds: a campaign's lift runs
(``<run>/lift-real``, ``<run>/lift-touching``) and robustness checks (``<run>/robustness``),
each lift naming the trial of the parent run it lifted (whose components hold the normalized
metrics); the object is the parent run's ``object`` setting. Validation is k-fold
cross-validation grouped by the lifted grasp (the repeated attempts of one grasp are never on
both sides of a split); the held-out log-loss and within-object AUC of the fitted weights are
compared with each single-metric weighting (its own intercepts and slope fitted on the same
training folds), with a bootstrap interval over grasps of each difference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize, special

from graspbo.choices import METRIC_NAMES, QUALITY_TERMS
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
#: The object name of outcomes whose parent run names none (e.g. a robot study).
UNNAMED_OBJECT = "(unnamed)"
#: Probabilities are clipped this far from 0 and 1 in the log-loss.
_EPS = 1e-12


class InsufficientDataError(ValueError):
    """Too few lift outcomes (or only lifts, or only drops) to fit and validate weights."""


@dataclass(frozen=True)
class LiftOutcomes:
    """Lift outcomes of force-closure grasps, one row per lift attempt.

    Attributes
    ----------
    features : ndarray of shape (n, len(terms))
        The lifted grasp's normalized metrics, one column per term.
    success : ndarray of shape (n,), bool
        Whether the attempt lifted the object.
    groups : ndarray of shape (n,), int
        Which grasp was lifted (one id per parent run and trial).
    objects : ndarray of shape (n,), int
        Which object was lifted, an index into ``object_names``.
    object_names : tuple of str
        The objects, sorted.
    excluded_by_object : dict of str to int
        Per object, the lift outcomes left out: their grasp had no force closure, or its trial
        is not stored.
    terms : tuple of str
        The metric of each column of ``features``: :data:`graspbo.choices.QUALITY_TERMS`, or
        the paper's four when some lifted grasp's record predates ``sup``.
    """

    features: np.ndarray
    success: np.ndarray
    groups: np.ndarray
    objects: np.ndarray
    object_names: tuple[str, ...]
    excluded_by_object: dict[str, int] = field(default_factory=dict)
    terms: tuple[str, ...] = QUALITY_TERMS

    def __post_init__(self) -> None:
        columns = self.features.shape[1] if self.features.ndim == 2 else -1
        if columns != len(self.terms):
            raise ValueError(f"{columns} feature columns for {len(self.terms)} terms "
                             f"{self.terms}")

    @property
    def n_grasps(self) -> int:
        """Distinct grasps lifted."""
        return int(np.unique(self.groups).size)

    @property
    def excluded(self) -> int:
        """Lift outcomes left out, of every object."""
        return sum(self.excluded_by_object.values())

    def of_object(self, name: str) -> LiftOutcomes:
        """The outcomes of object ``name`` alone.

        Raises
        ------
        InsufficientDataError
            When the outcomes hold no lift of that object.
        """
        if name not in self.object_names:
            known = ", ".join(self.object_names) or "none"
            raise InsufficientDataError(f"no lift outcomes of object {name!r} (objects: {known})")
        keep = self.objects == self.object_names.index(name)
        excluded = {name: self.excluded_by_object[name]} if name in self.excluded_by_object else {}
        return LiftOutcomes(self.features[keep], self.success[keep], self.groups[keep],
                            np.zeros(int(keep.sum()), dtype=int), (name,), excluded,
                            self.terms)


def lift_outcomes(store: RunStore) -> LiftOutcomes:
    """Every lift outcome of a force-closure grasp in ``store`` (module docstring).

    Parameters
    ----------
    store : RunStore
        The store holding optimization runs and their lift and robustness child runs.
    """
    runs = {run.name: run for run in store.list_runs()}
    parents: dict[str, dict[int, dict]] = {}
    rows: list[dict[str, Any]] = []
    success: list[bool] = []
    groups: list[int] = []
    objects: list[str] = []
    group_ids: dict[tuple[str, int], int] = {}
    excluded: dict[str, int] = {}
    for name in sorted(runs):
        parent, _, suffix = name.rpartition("/")
        if suffix not in LIFT_RUN_SUFFIXES or parent not in runs:
            continue
        if parent not in parents:
            parents[parent] = {t.index: t.components for t in store.trials(parent)}
        lifted_object = str(runs[parent].config.get("object") or UNNAMED_OBJECT)
        for lift in store.trials(name):
            index = int(lift.components["trial"])
            lifted = parents[parent].get(index)
            if lifted is None or not records_force_closure(lifted):
                excluded[lifted_object] = excluded.get(lifted_object, 0) + 1
                continue
            rows.append(lifted)
            success.append(bool(lift.components["success"]))
            groups.append(group_ids.setdefault((parent, index), len(group_ids)))
            objects.append(lifted_object)
    names, object_index = np.unique(np.asarray(objects, dtype=str), return_inverse=True)
    terms = QUALITY_TERMS if all("sup" in row for row in rows) else METRIC_NAMES
    features = [[float(row[term]) for term in terms] for row in rows]
    return LiftOutcomes(np.asarray(features, dtype=float).reshape(-1, len(terms)),
                        np.asarray(success, dtype=bool), np.asarray(groups, dtype=int),
                        np.asarray(object_index, dtype=int).reshape(-1),
                        tuple(str(n) for n in names), excluded, terms)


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
        The normalized metrics of each lifted grasp (:attr:`LiftOutcomes.terms`).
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
        Of the out-of-fold predictions (each fold's come from a model fitted on the other
        folds); the AUC over the pairs of a lift and a drop of the same object in the same
        fold (:func:`auc`), so both scores of a pair come from one model.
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
    object_names: tuple[str, ...]
    terms: tuple[str, ...] = QUALITY_TERMS

    def weights_line(self) -> str:
        """The fitted weights as ``"w1,w2,w3,w4"`` or ``"w1,w2,w3,w4,w5"`` (one per term, 4
        decimals, summing to exactly 1), as ``--weights`` reads them."""
        return format_weights(self.fitted.model.weights)


def format_weights(weights: Sequence[float]) -> str:
    """``"w1,w2,..."`` rounded to 4 decimals, the largest adjusted so they sum to 1."""
    rounded = np.round(np.asarray(weights, dtype=float) * 1e4).astype(int)
    rounded[int(np.argmax(rounded))] += 10_000 - int(rounded.sum())
    return ",".join(f"{int(v) // 10_000}.{int(v) % 10_000:04d}" for v in rounded)


def _bootstrap(outcomes: LiftOutcomes, pairing: np.ndarray, fitted: np.ndarray,
               others: dict[str, np.ndarray], replicates: int,
               rng: np.random.Generator) -> dict[str, tuple[Interval, Interval]]:
    """Intervals of the fitted model's log-loss and AUC (over the pairs within each label of
    ``pairing``) minus each other model's, from the same ``replicates`` resamples of the grasps
    (each grasp counted as often as it is drawn, all its outcomes with it)."""
    success = outcomes.success
    _, group_index = np.unique(outcomes.groups, return_inverse=True)
    n_groups = int(group_index.max()) + 1
    counts = rng.multinomial(n_groups, np.full(n_groups, 1.0 / n_groups), size=replicates)
    draws: dict[str, tuple[list[float], list[float]]] = {name: ([], []) for name in others}
    for weights in counts[:, group_index].astype(float):
        base = log_loss(fitted, success, weights), auc(fitted, success, weights, pairing)
        for name, other in others.items():
            draws[name][0].append(base[0] - log_loss(other, success, weights))
            draws[name][1].append(base[1] - auc(other, success, weights, pairing))

    def interval(estimate: float, values: list[float]) -> Interval:
        low, high = np.nanpercentile(values, [2.5, 97.5])
        return Interval(estimate, float(low), float(high))

    intervals = {}
    for name, other in others.items():
        losses, aucs = draws[name]
        intervals[name] = (
            interval(log_loss(fitted, success) - log_loss(other, success), losses),
            interval(auc(fitted, success, strata=pairing)
                     - auc(other, success, strata=pairing), aucs))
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
    x, y, objects = outcomes.features, outcomes.success, outcomes.objects
    if y.size < MIN_OUTCOMES:
        raise InsufficientDataError(f"{y.size} lift outcomes of force-closure grasps; "
                                    f"fitting weights needs at least {MIN_OUTCOMES}")
    if y.all() or not y.any():
        raise InsufficientDataError(f"all {y.size} lift outcomes are "
                                    f"{'lifts' if y.all() else 'drops'}; fitting weights "
                                    "needs both")
    try:
        fold = grouped_folds(outcomes.groups, folds, seed)
    except ValueError as error:
        raise InsufficientDataError(str(error)) from None
    n_objects = len(outcomes.object_names)
    terms = outcomes.terms
    candidates: dict[str, tuple[float, ...] | None] = {"fitted": None}
    for k, metric in enumerate(terms):
        candidates[metric] = tuple(float(i == k) for i in range(len(terms)))
    held_out = {name: np.empty(y.size) for name in candidates}
    for k in range(folds):
        train, test = fold != k, fold == k
        for name, weights in candidates.items():
            model = fit_lift_model(x[train], y[train], objects[train], n_objects=n_objects,
                                   weights=weights, penalty=penalty)
            held_out[name][test] = model.probability(x[test], objects[test])
    p = held_out.pop("fitted")
    # A lift and a drop are compared only within one object and one held-out fold, so both
    # scores come from the same fitted model: pooling the folds' predictions would compare
    # models whose intercepts differ by how often the other folds lifted, which biases a
    # pooled AUC below 0.5 even when the metrics carry no information.
    pairing = objects * folds + fold
    deltas = _bootstrap(outcomes, pairing, p, held_out, replicates, np.random.default_rng(seed))

    def score(name: str, probability: np.ndarray,
              intervals: tuple[Interval, Interval] | tuple[()] = ()) -> ModelScore:
        model = fit_lift_model(x, y, objects, n_objects=n_objects, weights=candidates[name],
                               penalty=penalty)
        return ModelScore(name, model, log_loss(probability, y),
                          auc(probability, y, strata=pairing), *intervals)

    return WeightFit(score("fitted", p),
                     tuple(score(name, q, deltas[name]) for name, q in held_out.items()),
                     int(y.size), outcomes.n_grasps, int(y.sum()), folds, outcomes.excluded,
                     outcomes.object_names, terms)


__all__ = [
    "DEFAULT_PENALTY",
    "LIFT_RUN_SUFFIXES",
    "MIN_OUTCOMES",
    "UNNAMED_OBJECT",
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
