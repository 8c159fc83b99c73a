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

from graspbo.objective.frames import pose_to_dict
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.problem import GraspProblem
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.optimize.strategy import Search, make_search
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
    session = RunSession.open(problem, store, name, resume=resume, on_replay=on_replay,
                              budget=budget)
    session.run_to(problem.config.n_trials if budget is None else budget, on_trial)
    if finish:
        store.finish_run(name)
    return session.result()


class RunSession:
    """A run being worked on: its stored trials and the live search that made (or replayed)
    them, so that it can be continued to a larger budget without a replay.

    Open one with :meth:`open`; :meth:`run_to` makes trials, :meth:`result` reports.
    """

    def __init__(self, problem: GraspProblem, store: RunStore, name: str,
                 trials: list[TrialRecord], on_replay: ReplayCallback | None) -> None:
        self.problem, self.store, self.name = problem, store, name
        self.trials = trials
        self.resumed = len(trials)
        self.replayed: int | None = None
        self.search = make_search(problem.config, problem.pose_space, problem)
        #: Whether the search asked before every trial it was told, as the uninterrupted run
        #: did (so its next proposal is that run's); told stored data alone, it is not.
        self.live = not trials
        self._on_replay = on_replay
        self._started = time.perf_counter()

    @classmethod
    def open(cls, problem: GraspProblem, store: RunStore, name: str, *, resume: bool,
             on_replay: ReplayCallback | None = None, budget: int | None = None
             ) -> RunSession:
        """Create the run ``name`` (or, with ``resume``, continue it) and bring the search to
        its stored trials: replayed when trials remain to be made (``budget``, default the
        config's), told as data when none do (a finished run shown again).

        Raises
        ------
        RunConflictError
            See :func:`open_run`.
        """
        trials = open_run(store, name, problem.config, resume=resume)
        session = cls(problem, store, name, trials, on_replay)
        total = problem.config.n_trials if budget is None else budget
        if trials and len(trials) < total:
            session._replay()
        else:
            session.search.tell_stored(trials)
        return session

    def _replay(self) -> None:
        """Replay the stored trials into the (fresh) search."""
        self.replayed = replay(self.search, self.trials, self._on_replay)
        self.live = True

    def run_to(self, budget: int, on_trial: TrialCallback | None = None) -> None:
        """Make trials until the run holds ``budget`` (stored ones count); a search told the
        stored data alone is replayed first, so the trials are those of an uninterrupted run.
        """
        if len(self.trials) >= budget:
            return
        if not self.live:  # told the data alone: a fresh search, replayed
            self.search = make_search(self.problem.config, self.problem.pose_space,
                                      self.problem)
            self._replay()
        problem, search = self.problem, self.search
        best = best_trial(self.trials) if self.trials else None
        for index in range(len(self.trials), budget):
            phase = search.next_phase
            ask_start = time.perf_counter()
            checks_before = problem.check_seconds
            x = search.ask(self.trials)
            check_time = problem.check_seconds - checks_before
            ask_time = time.perf_counter() - ask_start - check_time
            phases = search.ask_phases()
            point = problem.evaluate(x)
            outcome = point.outcome
            record = self.store.append_trial(self.name, TrialRecord(
                index=index,
                phase=phase,
                x=tuple(float(v) for v in x),
                y=point.evaluation.y,
                components=point.evaluation.as_dict(),
                pose=pose_to_dict(point.pose),
                failure=outcome.failure or outcome.infeasible_reason,
                timings={"simulation": point.seconds, "optimizer": ask_time,
                         "checks": check_time, **phases},
            ))
            search.tell(x, point.evaluation.y)
            self.trials.append(record)
            if best is None or record.y > best.y:
                best = record
            if on_trial is not None:
                on_trial(record, best, budget)

    def result(self) -> LoopResult:
        """The run so far: its trials, how many were resumed and replayed, the wall time since
        the session opened, and the search's own incumbent."""
        return LoopResult(self.name, list(self.trials), self.resumed,
                          time.perf_counter() - self._started,
                          robust_trial=self.search.incumbent(self.trials),
                          replayed_trials=self.replayed)


def replay(search: Search, trials: list[TrialRecord],
           on_replay: ReplayCallback | None = None) -> int:
    """Tell the stored ``trials`` to a fresh ``search``, asking before each as the loop did.

    Returns how many of them the search proposed again exactly. At the first proposal that
    differs, that trial and the rest are told as stored without asking. ``on_replay`` gets the
    progress (see :func:`run_loop`).
    """
    replayed = len(trials)
    for position, trial in enumerate(trials):
        if on_replay is not None:
            on_replay(position, len(trials))
        proposal = search.ask(trials[:position])
        if not np.array_equal(proposal, np.asarray(trial.x)):
            search.tell_stored(trials[position:])
            replayed = position
            break
        search.tell(proposal, trial.y)
    if on_replay is not None:
        on_replay(len(trials), len(trials))
    return replayed
