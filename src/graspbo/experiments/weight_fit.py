"""Q_m weights learned from lift outcomes, with held-out validation (``graspbo fit-weights``).

The paper notes that its metric weights "can also be optimized by other methods making Q_m more
robust". The model of a lift (:mod:`graspbo.experiments.lift_model`) is fitted to the lift tests
a run store holds (:mod:`graspbo.experiments.lift_data`). Validation is k-fold
cross-validation grouped by the lifted grasp (the repeated attempts of one grasp are never on
both sides of a split); the held-out log-loss and within-object AUC of the fitted weights are
compared with each single-metric weighting (its own intercepts and slope fitted on the same
training folds), with a bootstrap interval over grasps of each difference.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspbo.choices import QUALITY_TERMS, CheckTest
from graspbo.experiments.intervals import Interval
from graspbo.experiments.lift_data import InsufficientDataError, LiftOutcomes
from graspbo.experiments.lift_model import (
    DEFAULT_PENALTY,
    LiftModel,
    auc,
    fit_lift_model,
    grouped_folds,
    log_loss,
)

#: Fewest force-closure lift outcomes a fit accepts.
MIN_OUTCOMES = 20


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
    """The fitted weights against every single-metric weighting, validated held-out
    (``test``: of the lift or the transport outcomes, :attr:`LiftOutcomes.test`)."""

    fitted: ModelScore
    singles: tuple[ModelScore, ...]
    n_outcomes: int
    n_grasps: int
    n_lifts: int
    folds: int
    excluded: int
    object_names: tuple[str, ...]
    terms: tuple[str, ...] = QUALITY_TERMS
    test: CheckTest = "lift"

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
                     outcomes.object_names, terms, outcomes.test)


def compare_metrics(outcomes: LiftOutcomes, first: str, second: str, *, folds: int = 5,
                    seed: int = 0, replicates: int = 1000,
                    penalty: float = DEFAULT_PENALTY) -> tuple[Interval, Interval]:
    """The held-out log-loss and AUC of the one-metric model of ``first`` minus that of
    ``second``, on the folds and bootstrap resamples :func:`fit_weights` uses for the same
    ``seed`` (each model's intercepts and slope fitted on the training folds).

    Raises
    ------
    ValueError
        When a metric is not one of ``outcomes.terms``, or the folds cannot be made.
    """
    for metric in (first, second):
        if metric not in outcomes.terms:
            raise ValueError(f"no metric {metric!r} in the outcomes (terms: "
                             f"{', '.join(outcomes.terms)})")
    x, y, objects = outcomes.features, outcomes.success, outcomes.objects
    fold = grouped_folds(outcomes.groups, folds, seed)
    held_out = {}
    for metric in (first, second):
        weights = tuple(float(term == metric) for term in outcomes.terms)
        held_out[metric] = np.empty(y.size)
        for k in range(folds):
            train, test = fold != k, fold == k
            model = fit_lift_model(x[train], y[train], objects[train],
                                   n_objects=len(outcomes.object_names), weights=weights,
                                   penalty=penalty)
            held_out[metric][test] = model.probability(x[test], objects[test])
    pairing = objects * folds + fold
    deltas = _bootstrap(outcomes, pairing, held_out[first], {second: held_out[second]},
                        replicates, np.random.default_rng(seed))
    return deltas[second]


__all__ = [
    "MIN_OUTCOMES",
    "ModelScore",
    "WeightFit",
    "compare_metrics",
    "fit_weights",
    "format_weights",
]
