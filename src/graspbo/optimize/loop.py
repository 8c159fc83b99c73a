"""The optimization loop: ask, execute, score, store (committed), then tell.

Nothing is told to the optimizer before it is stored, and a resumed run replays its stored
trials into a fresh optimizer, so a run killed at any point (``kill -9`` in the middle of an
evaluation included) continues without losing or re-evaluating a stored trial; the trial that
was being evaluated when the process died was never stored, and is proposed and run again.

The replay repeats the optimizer's side of the run: before each stored trial is told, the
fresh optimizer is asked for its proposal, as the uninterrupted run was (no physics). So it
learns what that run learned on the way (MCMC chains that continue from ask to ask, points
the feasibility check rejected) and a resumed run proposes what the uninterrupted one would
have, trial for trial. Where a proposal differs from the stored trial (another code version or
machine), the replay stops asking and the rest is told as stored: the continuation is then
equivalent, not identical, and :attr:`LoopResult.replayed_trials` says where it parted.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from graspbo.bo import BayesianOptimizer
from graspbo.bo.base import AskTellOptimizer
from graspbo.objective.frames import pose_to_dict
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.problem import GraspProblem, make_optimizer, plateau_spacing
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunExistsError, RunNotFoundError, RunStore, TrialRecord, best_trial

TrialCallback = Callable[[TrialRecord, TrialRecord, int], None]
#: Progress of a resumed run's replay: stored trials replayed so far, and how many are stored.
ReplayCallback = Callable[[int, int], None]


class RunConflictError(ValueError):
    """The requested run clashes with what the store holds (name taken, other config)."""


@dataclass(frozen=True)
class LoopResult:
    """The trials of a completed run and where the time went."""

    name: str
    trials: list[TrialRecord]
    resumed_trials: int
    wall_time: float
    robust_trial: int | None = None
    replayed_trials: int | None = None
    """Of the resumed trials, how many the replay proposed again as stored (all of them when
    the continuation is exact); None when no stored trial was replayed."""

    @property
    def best(self) -> TrialRecord:
        """The trial with the highest y (the first of equals)."""
        return best_trial(self.trials)


def open_run(
    store: RunStore, name: str, config: OptimizeConfig, *, resume: bool
) -> list[TrialRecord]:
    """Create the run ``name`` (or, with ``resume``, continue it) and return its stored trials.

    Raises
    ------
    RunConflictError
        Without ``resume`` the name is taken; with it, the stored run has another config.
    """
    payload = config.stored()
    if not resume:
        try:
            store.create_run(name, payload, config.seed)
        except RunExistsError as error:
            raise RunConflictError(f"{error} (pass --resume {name} to continue it)") from None
        return []
    run, _created = store.ensure_run(name, payload, config.seed)
    conflict = resume_conflict(name, run.config, config)
    if conflict is not None:
        raise RunConflictError(conflict)
    return store.trials(name)


def resume_conflict(name: str, stored: Mapping[str, Any], config: OptimizeConfig) -> str | None:
    """Why ``config`` cannot continue the stored run ``name`` whose config is ``stored``: the
    run is not an optimization (a campaign, a study...) or was started with other settings
    (said one by one). None when it can: only the budget and the answer's check differ."""
    kind = stored.get("kind")
    if kind != "optimize":
        return (f"run {name!r} is of kind {kind!r}, not an optimization; give --resume the "
                "name of an optimization run, or --name a new one")
    differences = OptimizeConfig.from_dict(dict(stored)).problem_differences(config)
    if differences:
        return (f"run {name!r} was started with other settings: {differences}; resume it "
                "with the same object, mode, objective, weights, init, seed, sensing and space")
    return None


def budget_conflict(name: str, stored: Mapping[str, Any], config: OptimizeConfig, *,
                    extend: bool) -> str | None:
    """Why ``config``'s budget cannot continue the stored run ``name`` (config ``stored``), or
    None when it can.

    A resume keeps the run's budget: another number of iterations is refused, naming
    ``--extend-budget``; with ``extend``, a larger one is taken (stored by
    :func:`grow_budget`) and a smaller one still refused, as the trials it would leave out are
    already stored.
    """
    had = stored.get("iterations")
    if not isinstance(had, int) or config.iterations == had:
        return None
    if not extend:
        return (f"run {name!r} has a budget of {had} iterations (now {config.iterations}): "
                f"resume it without --iterations to continue it as it was started, or add "
                f"--extend-budget to grow it to {config.iterations}")
    if config.iterations < had:
        return (f"run {name!r} has a budget of {had} iterations (now {config.iterations}): "
                "a budget can grow, not shrink")
    return None


def grow_budget(store: RunStore, name: str, config: OptimizeConfig) -> None:
    """Store ``config`` (a larger budget, :func:`budget_conflict`) as the run ``name``'s, and
    reopen the run and its robustness check when they were finished, so the run continues to
    the new budget and checks again; stored before any new trial, so a resume after a crash
    continues to it."""
    store.update_run_config(name, config.stored(), reopen=True)
    try:
        check = store.get_run(f"{name}/{ROBUSTNESS_RUN}")
    except RunNotFoundError:
        return
    store.update_run_config(check.name, check.config, reopen=True)


def run_loop(
    problem: GraspProblem,
    store: RunStore,
    name: str,
    *,
    resume: bool = False,
    on_trial: TrialCallback | None = None,
    budget: int | None = None,
    finish: bool = True,
    on_replay: ReplayCallback | None = None,
) -> LoopResult:
    """Run (or continue) the optimization ``name`` of ``problem.config`` to its full budget.

    Parameters
    ----------
    problem : GraspProblem
        The executor, pose space and evaluation function.
    store : RunStore
        Where every trial is committed before the optimizer is told of it.
    name : str
        The run's name in the store.
    resume : bool
        Continue the run ``name`` when it exists (start it otherwise).
    on_trial : callable or None
        Called after each new trial with ``(trial, best_so_far, n_total)``.
    budget : int or None
        Trials to reach (default ``config.n_trials``); trials stored beyond it are kept.
    finish : bool
        Mark the run finished at the end (a caller that may extend it later says no).
    on_replay : callable or None
        Progress of a resumed run's replay (see the module), called with ``(replayed,
        stored)`` before the first stored trial is replayed and after each.
    """
    config = problem.config
    n_total = config.n_trials if budget is None else budget
    start = time.perf_counter()
    trials = open_run(store, name, config, resume=resume)
    optimizer = make_optimizer(config, problem.pose_space, problem)
    replayed = None
    if trials and len(trials) < n_total:
        replayed = replay(optimizer, config, trials, on_replay)
    elif trials:  # nothing left to propose: the data alone
        optimizer.tell(np.array([t.x for t in trials]), np.array([t.y for t in trials]))
    resumed = len(trials)
    best = best_trial(trials) if trials else None
    for index in range(len(trials), n_total):
        phase = optimizer.next_phase
        ask_start = time.perf_counter()
        checks_before = problem.check_seconds
        x = _ask(optimizer, config, trials)
        check_time = problem.check_seconds - checks_before
        ask_time = time.perf_counter() - ask_start - check_time
        phases = optimizer_phases(optimizer)
        point = problem.evaluate(x)
        outcome = point.outcome
        record = store.append_trial(name, TrialRecord(
            index=index,
            phase=phase,
            x=tuple(float(v) for v in x),
            y=point.evaluation.y,
            components=point.evaluation.as_dict(),
            pose=pose_to_dict(point.pose),
            failure=outcome.failure or outcome.infeasible_reason,
            timings={"simulation": point.seconds, "optimizer": ask_time, "checks": check_time,
                     **phases},
        ))
        optimizer.tell(x, point.evaluation.y)
        trials.append(record)
        if best is None or record.y > best.y:
            best = record
        if on_trial is not None:
            on_trial(record, best, n_total)
    if finish:
        store.finish_run(name)
    return LoopResult(name, trials, resumed, time.perf_counter() - start,
                      robust_trial=_unscented_incumbent(optimizer, trials),
                      replayed_trials=replayed)


#: Prefix of the keys of a trial's timings that split its ask's optimizer time by phase.
PHASE_PREFIX = "optimizer_"


def optimizer_phases(optimizer: AskTellOptimizer) -> dict[str, float]:
    """The last ask's optimizer time by phase (:attr:`BayesianOptimizer.ask_timings`, without
    the feasibility checks, which the trial's ``checks`` time counts), keyed ``optimizer_*``."""
    if not isinstance(optimizer, BayesianOptimizer):
        return {}
    return {PHASE_PREFIX + name: seconds for name, seconds in optimizer.ask_timings.items()
            if name != "feasibility"}


def _ask(optimizer: AskTellOptimizer, config: OptimizeConfig,
         trials: list[TrialRecord]) -> np.ndarray:
    """The loop's proposal after ``trials`` (the run's and the replay's: they must agree)."""
    if isinstance(optimizer, BayesianOptimizer):
        optimizer.spacing = plateau_spacing(config, trials)
    proposal: np.ndarray = optimizer.ask()
    return proposal


def replay(optimizer: AskTellOptimizer, config: OptimizeConfig, trials: list[TrialRecord],
           on_replay: ReplayCallback | None = None) -> int:
    """Tell the stored ``trials`` to a fresh ``optimizer``, asking before each as the loop did.

    Returns how many of them the optimizer proposed again exactly. At the first proposal that
    differs, that trial and the rest are told as stored without asking. ``on_replay`` gets the
    progress (see :func:`run_loop`).
    """
    replayed = len(trials)
    for position, trial in enumerate(trials):
        if on_replay is not None:
            on_replay(position, len(trials))
        proposal = _ask(optimizer, config, trials[:position])
        if not np.array_equal(proposal, np.asarray(trial.x)):
            rest = trials[position:]
            optimizer.tell(np.array([t.x for t in rest]), np.array([t.y for t in rest]))
            replayed = position
            break
        optimizer.tell(proposal, trial.y)
    if on_replay is not None:
        on_replay(len(trials), len(trials))
    return replayed


def _unscented_incumbent(optimizer: AskTellOptimizer, trials: list[TrialRecord]) -> int | None:
    """Index of the trial the unscented BO takes for its answer (None without input noise)."""
    if not (isinstance(optimizer, BayesianOptimizer) and optimizer.settings.input_noise
            and trials):
        return None
    x, _, _ = optimizer.robust_best()
    gaps = [float(np.abs(np.asarray(t.x) - x).max()) for t in trials]
    return trials[int(np.argmin(gaps))].index
