"""A run and its robustness check, extended once when the check's answer does not always lift.

After the budget the robustness check lifts the best distinct grasps (force-closure ones
first) in a perturbed world (:mod:`graspbo.optimize.robustness`). When its answer lifts in
every attempt, that is the run's answer. When it does not (or no trial touched the object),
the search has not yet found a grasp that holds under the perturbations, and more trials are
the remedy: the run continues for ``config.robustness_extension`` trials, at most its budget
(the same live search, :class:`~graspbo.optimize.loop.RunSession`: nothing is replayed), and
the check is made again over the best grasps of all its trials and the first check's
candidates, reusing every stored attempt, so the answer never lifts less often in the check
than the first one did (what it buys is measured in docs/bench_robust.md).

Crash safety follows the loop's: the run and its check are marked finished only at the very
end, the first check is always made over the first ``config.n_trials`` trials (after a restart,
from its stored attempts), and a resumed run that holds more trials was being extended, so a
resumed run decides as the uninterrupted one did.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass

from graspbo.executor import object_rest
from graspbo.optimize.config import extension_trials
from graspbo.optimize.loop import LoopResult, ReplayCallback, RunSession, TrialCallback
from graspbo.optimize.other_engine import OtherEngine
from graspbo.optimize.problem import GraspProblem
from graspbo.optimize.robustness import (
    ROBUSTNESS_RUN,
    CheckProgress,
    RobustnessReport,
    check_robustness,
)
from graspbo.store import RunNotFoundError, RunStore


@dataclass(frozen=True)
class CheckedRun:
    """A run, its robustness check, and the check that extended it.

    Attributes
    ----------
    result : LoopResult
        Every trial of the run, the extension's included.
    report : RobustnessReport or None
        The final check; ``None`` when the run makes none (no lift test, or no attempts).
    first_report : RobustnessReport or None
        The check over the first ``config.n_trials`` trials, when it led to the extension.
    extended : int
        Trials the extension added (0 without one).
    check_seconds : float
        Wall time of the checks (their lift attempts).
    """

    result: LoopResult
    report: RobustnessReport | None
    first_report: RobustnessReport | None = None
    extended: int = 0
    check_seconds: float = 0.0


def run_and_check(problem: GraspProblem, store: RunStore, name: str, *, resume: bool = False,
                  on_trial: TrialCallback | None = None,
                  on_check_attempt: CheckProgress | None = None,
                  on_replay: ReplayCallback | None = None, lift_workers: int = 1,
                  on_open: Callable[[], None] | None = None) -> CheckedRun:
    """Run (or continue) the optimization ``name``, check its answer, extend it once if needed.

    Parameters
    ----------
    problem : GraspProblem
        The run's problem; its config gives the budget, the check and the extension.
    store : RunStore
        Where the trials and the check's attempts are stored.
    name : str
        The run's name.
    resume : bool
        Continue the run ``name`` when it exists.
    on_trial, on_check_attempt, on_replay : callable or None
        Progress of the trials (:func:`~graspbo.optimize.loop.run_loop`), of the checks'
        lift attempts (:func:`~graspbo.optimize.robustness.check_robustness`) and of a resumed
        run's replay of its stored trials (``run_loop``; not the extension's).
    lift_workers : int
        Processes the checks lift in (default 1; see
        :func:`~graspbo.optimize.robustness.check_robustness`): the same answer, sooner.
    on_open : callable or None
        Called once the run is open (created, or accepted for resuming), before any trial:
        where a process claims it (:meth:`graspbo.optimize.heartbeat.Ownership.start`).
    """
    config = problem.config
    checking = config.lift_best and config.robustness_attempts > 0
    finished = resume and _finished(store, name)  # a complete run, shown again
    session = RunSession.open(problem, store, name, resume=resume, on_replay=on_replay)
    if on_open is not None:
        on_open()
    session.run_to(config.n_trials, on_trial)
    if not checking:
        store.finish_run(name)
        return CheckedRun(session.result(), None)
    result = session.result()
    extending = config.robustness_extension > 0 and not finished
    start = time.perf_counter()
    first_report = _check(problem, store, result, config.n_trials, on_check_attempt,
                          finish=not extending, workers=lift_workers)
    seconds = time.perf_counter() - start
    # More trials stored than the budget: the run was extended (or being extended).
    was_extended = len(result.trials) > config.n_trials
    if not was_extended and (not extending or first_report.a_candidate_always_lifts):
        _finish(store, name, extending)
        return CheckedRun(result, first_report, check_seconds=seconds)
    if not finished:
        # the live search continues: no replay of the trials it made
        session.run_to(config.n_trials + extension_trials(config), on_trial)
        result = session.result()
    start = time.perf_counter()
    report = _check(problem, store, result, len(result.trials), on_check_attempt,
                    finish=not finished, include=[c.trial for c in first_report.candidates],
                    workers=lift_workers)
    if not finished:
        store.finish_run(name)
    return CheckedRun(result, report, first_report, len(result.trials) - config.n_trials,
                      seconds + time.perf_counter() - start)


def _finished(store: RunStore, name: str) -> bool:
    try:
        return store.get_run(name).status == "finished"
    except RunNotFoundError:
        return False


def _check(problem: GraspProblem, store: RunStore, result: LoopResult, n_trials: int,
           on_attempt: CheckProgress | None, *, finish: bool,
           include: Sequence[int] = (), workers: int = 1) -> RobustnessReport:
    config = problem.config
    world = problem.world if config.cross_check else None  # None: the run's engine only
    with (OtherEngine.of(world, object_rest(problem.executor)) if world is not None
          else nullcontext()) as other:
        return check_robustness(problem, store, result.name, result.trials[:n_trials],
                                count=config.robustness_candidates,
                                attempts=config.robustness_attempts, first=result.robust_trial,
                                on_attempt=on_attempt, finish=finish, include=include,
                                workers=workers, test=config.check_test, other=other)


def _finish(store: RunStore, name: str, check_left_open: bool) -> None:
    if check_left_open:
        store.finish_run(f"{name}/{ROBUSTNESS_RUN}")
    store.finish_run(name)


__all__ = ["CheckedRun", "extension_trials", "run_and_check"]
