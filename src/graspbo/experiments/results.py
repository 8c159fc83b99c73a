"""A campaign's results read back from the run store, and the statistics the tables show.

Everything here is pure data and arithmetic (no simulator, no plotting), so it is tested
against independent computations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from graspbo.experiments.presets import METRICS, metric_of
from graspbo.experiments.tasks import LIFT_REAL, LIFT_TRIALS
from graspbo.objective import GOOD_GRASP
from graspbo.store import RunNotFoundError, RunReader, SessionRecord, TrialRecord, best_trial

#: The range of the scores a report plots, where its bands are cut: y_simple and Q_m lie in
#: [0, 1] (the heuristic bonus of y_gr can lift a mean above 1; the band then ends there).
SCORE_RANGE = (0.0, 1.0)


@dataclass(frozen=True)
class Optimization:
    """One stored optimization of a campaign with its lift tests."""

    run: str
    cell: str
    label: str
    object: str
    mode: str
    objective: str
    weights: tuple[float, ...]
    world: str
    rep: int
    seed: int
    n_init: int
    trials: tuple[TrialRecord, ...]
    finished: bool
    lift_real: tuple[TrialRecord, ...] = ()
    lift_trials: tuple[TrialRecord, ...] = ()
    world_spec: dict[str, Any] = field(default_factory=dict)
    strategy: str = "paper"

    @property
    def robust(self) -> bool:
        """Whether the robustness check chose the run's answer (every strategy but the
        paper's)."""
        return self.strategy != "paper"

    @property
    def metric(self) -> str | None:
        """The metric carrying all of Q_m's weight, if one does."""
        weights = self.weights
        if len(weights) != 4:
            raise ValueError(f"weights must have 4 entries (iso, eps, vol, uni), got {weights}")
        return metric_of(weights)

    @property
    def best(self) -> TrialRecord:
        """The trial with the highest y (the first of equals)."""
        return best_trial(self.trials)

    @property
    def answer(self) -> TrialRecord:
        """The grasp the run found: the trial its lift test took (the robustness check's
        choice in a robust cell), else the best trial."""
        index = self.lift_real[0].components.get("trial") if self.lift_real else None
        if index is None:
            return self.best
        return next(t for t in self.trials if t.index == int(index))

    def values(self, component: str = "y") -> np.ndarray:
        """``component`` of every trial in order (``"y"`` or an Evaluation field)."""
        if component == "y":
            return np.array([t.y for t in self.trials], dtype=float)
        return np.array([float(t.components.get(component) or 0.0) for t in self.trials])


@dataclass
class CampaignData:
    """A campaign as stored: its settings, its optimizations and its sessions."""

    name: str
    record: dict[str, Any]
    optimizations: list[Optimization] = field(default_factory=list)
    sessions: list[SessionRecord] = field(default_factory=list)

    @property
    def preset(self) -> str:
        """The preset the campaign ran."""
        return str(self.record["preset"])

    @property
    def wall_time(self) -> float:
        """Seconds spent in every invocation of the campaign, summed."""
        return float(sum(s.wall_time for s in self.sessions))

    def cells(self) -> dict[str, list[Optimization]]:
        """Finished optimizations grouped by cell key, in campaign order."""
        groups: dict[str, list[Optimization]] = {}
        for optimization in self.optimizations:
            if optimization.finished and optimization.trials:
                groups.setdefault(optimization.cell, []).append(optimization)
        return groups

    def objects(self) -> list[str]:
        """The objects in campaign order."""
        return list(dict.fromkeys(o.object for o in self.optimizations))

    def part(self, *, robust: bool) -> CampaignData:
        """The campaign restricted to its robust cells, or to the paper's."""
        return CampaignData(self.name, self.record,
                            [o for o in self.optimizations if o.robust == robust], self.sessions)


def campaign_names(store: RunReader) -> list[str]:
    """Names of the campaigns a store holds, in creation order."""
    return [run.name for run in store.list_runs() if run.config.get("kind") == "campaign"]


def _lift_trials(store: RunReader, name: str) -> tuple[TrialRecord, ...]:
    try:
        return tuple(store.trials(name))
    except RunNotFoundError:
        return ()


def load_campaign(store: RunReader, name: str) -> CampaignData:
    """Read the campaign ``name`` from ``store``.

    Raises
    ------
    ValueError
        The store has no campaign of that name.
    """
    runs = store.list_runs()
    records = {run.name: run for run in runs}
    campaign = records.get(name)
    if campaign is None or campaign.config.get("kind") != "campaign":
        known = ", ".join(campaign_names(store)) or "none"
        raise ValueError(f"no campaign named {name!r} in {store.path} (campaigns: {known})")
    data = CampaignData(name, campaign.config, sessions=store.sessions(name))
    for run in runs:
        config = run.config
        extra = config.get("extra") or {}
        if config.get("kind") == "optimize" and extra.get("campaign") == name:
            data.optimizations.append(Optimization(
                run=run.name, cell=extra["cell"], label=extra.get("label", extra["cell"]),
                object=config["object"], mode=config["mode"], objective=config["objective"],
                weights=tuple(config["weights"]), world=extra["world"]["kind"],
                rep=int(extra["rep"]), seed=int(config["seed"]), n_init=int(config["n_init"]),
                trials=tuple(store.trials(run.name)), finished=run.status == "finished",
                lift_real=_lift_trials(store, f"{run.name}/{LIFT_REAL}"),
                lift_trials=_lift_trials(store, f"{run.name}/{LIFT_TRIALS}"),
                world_spec=dict(extra["world"]), strategy=str(extra.get("strategy", "paper")),
            ))
    return data


# ---------------------------------------------------------------------------------- statistics
def mean_ci(values: np.ndarray | list[float], level: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of its Student-t confidence interval (NaN half-width for n < 2)."""
    array = np.asarray(values, dtype=float)
    if array.size == 0:
        return math.nan, math.nan
    mean = float(array.mean())
    if array.size < 2:
        return mean, math.nan
    scale = float(array.std(ddof=1)) / math.sqrt(array.size)
    return mean, float(stats.t.ppf(0.5 + level / 2.0, array.size - 1) * scale)


@dataclass(frozen=True)
class Band:
    """Mean best-so-far curve over repetitions with its confidence band; ``trial`` holds the
    trial numbers, from 0 (a trial's index in the store, as everywhere in graspbo)."""

    trial: np.ndarray
    mean: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    n_runs: int


def best_so_far_band(curves: list[np.ndarray], level: float = 0.95, *,
                     bounds: tuple[float, float] = SCORE_RANGE) -> Band:
    """Mean and ``level`` t-interval of the best-so-far of each curve, trial by trial.

    Curves of unequal length are cut to the shortest. The interval is cut to ``bounds``, the
    range of the score (with few runs the t-interval of a mean of scores in [0, 1] reaches far
    outside it), but never so far that it leaves out the mean.
    """
    if not curves:
        raise ValueError("best_so_far_band needs at least one curve")
    length = min(len(c) for c in curves)
    best = np.array([np.maximum.accumulate(np.asarray(c, dtype=float)[:length]) for c in curves])
    mean = best.mean(axis=0)
    if best.shape[0] > 1:
        scale = best.std(axis=0, ddof=1) / math.sqrt(best.shape[0])
        half = stats.t.ppf(0.5 + level / 2.0, best.shape[0] - 1) * scale
    else:
        half = np.zeros(length)
    lower = np.minimum(np.maximum(mean - half, bounds[0]), mean)
    upper = np.maximum(np.minimum(mean + half, bounds[1]), mean)
    return Band(np.arange(length), mean, lower, upper, best.shape[0])


def time_to_threshold(trials: tuple[TrialRecord, ...] | list[TrialRecord],
                      threshold: float = GOOD_GRASP) -> float | None:
    """Seconds of simulation and optimizer time until y first exceeded ``threshold``."""
    elapsed = 0.0
    for trial in trials:
        elapsed += trial.timings.get("simulation", 0.0) + trial.timings.get("optimizer", 0.0)
        if trial.y > threshold:
            return elapsed
    return None


def found_values(optimizations: list[Optimization], component: str = "y") -> np.ndarray:
    """``component`` of each optimization's found grasp (:attr:`Optimization.answer`)."""
    values = []
    for optimization in optimizations:
        found = optimization.answer
        values.append(found.y if component == "y"
                      else float(found.components.get(component) or 0))
    return np.array(values, dtype=float)


def lift_successes(records: tuple[TrialRecord, ...]) -> int:
    """Number of successful lifts among lift-test records."""
    return sum(1 for record in records if record.y > 0.0)


def lift_tally(optimizations: list[Optimization]) -> tuple[int, int]:
    """Successful and attempted perturbed-world lifts of the optimizations' answers."""
    return (sum(lift_successes(o.lift_real) for o in optimizations),
            sum(len(o.lift_real) for o in optimizations))


def transfer_successes(data: CampaignData) -> dict[str, int]:
    """Successful perturbed-world lifts of the optima of the paper's cells, per metric, over
    all objects."""
    counts = dict.fromkeys(METRICS, 0)
    for optimization in data.part(robust=False).optimizations:
        metric = optimization.metric
        if metric is not None and optimization.finished:
            counts[metric] += lift_successes(optimization.lift_real)
    return counts


def weights_from_successes(counts: dict[str, int]) -> tuple[float, float, float, float]:
    """Q_m weights proportional to each metric's successes (the paper's rule for Table V).

    Raises
    ------
    ValueError
        No metric had a success (the weights would be undefined).
    """
    total = sum(counts.get(m, 0) for m in METRICS)
    if total == 0:
        raise ValueError("the transfer campaign has no successful lift: its successes cannot "
                         "weight Q_m; give --weights instead")
    shares = [counts.get(m, 0) / total for m in METRICS]
    shares[-1] = 1.0 - sum(shares[:-1])  # exact sum of 1 despite rounding
    return (shares[0], shares[1], shares[2], max(shares[3], 0.0))


def transfer_weights(store: RunReader, name: str) -> tuple[float, float, float, float]:
    """The ``real`` preset's Q_m weights from the stored transfer campaign ``name``."""
    data = load_campaign(store, name)
    if data.preset != "transfer":
        raise ValueError(f"campaign {name!r} ran the {data.preset} preset, not transfer")
    return weights_from_successes(transfer_successes(data))
