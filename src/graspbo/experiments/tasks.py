"""One campaign task: an optimization and the lift tests of its result, run in any process.

A task writes its runs into a run store: the campaign's own store when the worker can reach it
(local processes), or a private temporary store on the worker (a Dask cluster), seeded with the
trials the campaign store already holds. Either way it returns every trial of its runs, and the
campaign copies into its store whatever it does not have yet. Each run's trials are committed one
by one before the optimizer is told of them, so a task that is killed and started again resumes
from its last stored trial.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from graspbo.experiments.worlds import WorldCache, process_worlds
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
from graspbo.optimize.loop import open_run
from graspbo.optimize.robustness import ROBUSTNESS_RUN, check_robustness
from graspbo.store import RunNotFoundError, RunReader, RunStore, TrialRecord, best_trial
from graspbo.world import WorldSpec

#: Suffixes of a task's lift-test runs.
LIFT_REAL = "lift-real"
LIFT_TRIALS = "lift-touching"


@dataclass(frozen=True)
class Task:
    """An optimization of a campaign and the tests of its outcome.

    Parameters
    ----------
    campaign : str
        Name of the campaign.
    run : str
        Name of the optimization's run.
    cell_key, label : str
        The cell (see :class:`graspbo.experiments.presets.Cell`) and its table label.
    rep : int
        Repetition number within the cell.
    config : OptimizeConfig
        The optimization (its seed derived from the campaign seed and the cell).
    world : WorldSpec
        Where the optimization runs.
    real_world : WorldSpec or None
        The perturbed world of the lift tests, when there are any.
    lift_real : int
        Lift attempts of the optimum in ``real_world``.
    lift_trials : bool
        Lift the trials whose fingertips touched the object (feasible, collision free) in
        ``real_world``, in order, until one holds.
    robust : bool
        The answer the lift tests take is the one the robustness check chooses (stored as
        ``<run>/robustness``), not the best trial.
    """

    campaign: str
    run: str
    cell_key: str
    label: str
    rep: int
    config: OptimizeConfig
    world: WorldSpec
    real_world: WorldSpec | None = None
    lift_real: int = 0
    lift_trials: bool = False
    robust: bool = False

    def run_names(self) -> list[str]:
        """Every run this task writes, the optimization first."""
        names = [self.run]
        if self.robust:
            names.append(f"{self.run}/{ROBUSTNESS_RUN}")
        if self.lift_real:
            names.append(f"{self.run}/{LIFT_REAL}")
        if self.lift_trials:
            names.append(f"{self.run}/{LIFT_TRIALS}")
        return names


@dataclass(frozen=True)
class RunPayload:
    """A run as a task hands it over: its identity, its trials and whether it is finished."""

    name: str
    config: dict[str, Any]
    seed: int | None
    trials: tuple[TrialRecord, ...]
    finished: bool


@dataclass(frozen=True)
class TaskResult:
    """What a task produced (every trial of its runs) and how long it took."""

    task: Task
    runs: tuple[RunPayload, ...]
    new_trials: int
    wall_time: float
    summary: dict[str, Any] = field(default_factory=dict)


def read_payloads(store: RunReader, names: list[str]) -> list[RunPayload]:
    """The runs ``names`` that ``store`` holds, with their trials."""
    payloads = []
    for name in names:
        try:
            run = store.get_run(name)
        except RunNotFoundError:
            continue
        payloads.append(RunPayload(run.name, run.config, run.seed, tuple(store.trials(name)),
                                   run.status == "finished"))
    return payloads


def write_payloads(store: RunStore, payloads: list[RunPayload] | tuple[RunPayload, ...]) -> int:
    """Copy into ``store`` the runs and trials of ``payloads`` it lacks; return trials added.

    Raises
    ------
    ValueError
        A stored run has another config, or a stored trial differs from the payload's.
    """
    added = 0
    for payload in payloads:
        run, _created = store.ensure_run(payload.name, payload.config, payload.seed)
        if run.config != payload.config:
            raise ValueError(f"run {payload.name!r} in {store.path} has another configuration")
        stored = store.trials(payload.name)
        for old, new in zip(stored, payload.trials, strict=False):
            if old.index != new.index or old.x != new.x or old.y != new.y:
                raise ValueError(
                    f"run {payload.name!r}: stored trial {old.index} differs from the worker's"
                )
        for trial in payload.trials[len(stored):]:
            store.append_trial(payload.name, trial)
            added += 1
        if payload.finished and run.status != "finished":
            store.finish_run(payload.name)
    return added


def _lift_payload(task: Task, kind: str, best: TrialRecord) -> dict[str, Any]:
    assert task.real_world is not None
    return {"kind": "lift", "test": kind, "of": task.run, "campaign": task.campaign,
            "world": task.real_world.as_dict(), "attempts": task.lift_real,
            "optimum_index": best.index}


def _lift_record(index: int, trial: TrialRecord, result: Any, attempt: int,
                 seconds: float) -> TrialRecord:
    return TrialRecord(
        index=index, phase=trial.phase, x=trial.x, y=1.0 if result.success else 0.0,
        components={"success": bool(result.success), "rise": result.rise, "slip": result.slip,
                    "reason": result.reason, "trial": trial.index, "attempt": attempt,
                    "trial_y": trial.y},
        pose=trial.pose, failure=result.reason, timings={"simulation": seconds},
    )


def _lift_optimum(task: Task, store: RunStore, best: TrialRecord, worlds: WorldCache) -> None:
    name = f"{task.run}/{LIFT_REAL}"
    run, _ = store.ensure_run(name, _lift_payload(task, LIFT_REAL, best), task.config.seed)
    if run.status == "finished":
        return
    assert task.real_world is not None and best.pose is not None
    executor = worlds.perturbed(task.real_world)
    pose = pose_from_dict(best.pose)
    # Attempt 0 is the placement the optimization itself saw (in a perturbed-world run); each
    # test is a fresh placement of the object.
    for attempt in range(len(store.trials(name)) + 1, task.lift_real + 1):
        start = time.perf_counter()
        result = executor.lift(pose, attempt=attempt)
        store.append_trial(name, _lift_record(attempt - 1, best, result, attempt,
                                              time.perf_counter() - start))
    store.finish_run(name)


def touches(trial: TrialRecord) -> bool:
    """Whether a trial was a feasible, collision-free pose whose fingertips touched the object."""
    c = trial.components
    return c.get("Q_c") == 1.0 and c.get("n_j") == 0 and (c.get("n_c") or 0) > 0


def _lift_trials(task: Task, store: RunStore, trials: list[TrialRecord],
                 best: TrialRecord, worlds: WorldCache) -> None:
    name = f"{task.run}/{LIFT_TRIALS}"
    run, _ = store.ensure_run(name, _lift_payload(task, LIFT_TRIALS, best), task.config.seed)
    if run.status == "finished":
        return
    assert task.real_world is not None
    executor = worlds.perturbed(task.real_world)
    done = store.trials(name)
    if any(t.y > 0.0 for t in done):
        store.finish_run(name)
        return
    tested = {int(t.components["trial"]) for t in done}
    candidates = [(t, t.pose) for t in trials if t.pose is not None and touches(t)]
    for trial, pose in candidates:
        if trial.index in tested:
            continue
        start = time.perf_counter()
        # Attempt 0: the same placement as when the trial was executed.
        result = executor.lift(pose_from_dict(pose), attempt=0)
        record = _lift_record(len(done), trial, result, 0, time.perf_counter() - start)
        done.append(store.append_trial(name, record))
        if result.success:
            break
    store.finish_run(name)


def _summary(trials: list[TrialRecord], store: RunStore, task: Task) -> dict[str, Any]:
    best = best_trial(trials)
    summary: dict[str, Any] = {
        "best_y": best.y, "best_y_simple": best.components.get("y_simple"),
        "n_trials": len(trials),
    }
    if task.lift_real:
        lifts = store.trials(f"{task.run}/{LIFT_REAL}")
        summary["lift_real"] = f"{sum(t.y > 0 for t in lifts)}/{len(lifts)}"
    if task.lift_trials:
        lifts = store.trials(f"{task.run}/{LIFT_TRIALS}")
        summary["any_trial_lifts"] = any(t.y > 0 for t in lifts)
    return summary


def execute_task(task: Task, store: RunStore,
                 worlds: WorldCache | None = None) -> tuple[int, dict[str, Any]]:
    """Run (or finish) ``task`` against ``store``; return the new trial count and a summary.

    ``worlds`` holds the simulation worlds to reuse (default: this process's cache).
    """
    worlds = worlds or process_worlds()
    config = task.config
    before = sum(len(p.trials) for p in read_payloads(store, task.run_names()))
    executor = worlds.executor(task.world)
    problem = GraspProblem(config, executor=executor)
    trials = open_run(store, task.run, config, resume=True)
    robust_trial = None
    if len(trials) < config.n_trials or store.get_run(task.run).status != "finished":
        result = run_loop(problem, store, task.run, resume=True)
        trials, robust_trial = result.trials, result.robust_trial
    best = best_trial(trials)
    if task.robust:
        # the check's placements come after the lift test's (attempts 1..lift_real), so in a
        # perturbed-world optimization it never sees the placement the answer is tested in
        report = check_robustness(problem, store, task.run, trials,
                                  count=config.robustness_candidates,
                                  attempts=config.robustness_attempts, first=robust_trial,
                                  first_attempt=task.lift_real + 1)
        if report.answer is not None:
            best = next(t for t in trials if t.index == report.answer.trial)
    if task.lift_real:
        _lift_optimum(task, store, best, worlds)
    if task.lift_trials:
        _lift_trials(task, store, trials, best, worlds)
    after = sum(len(p.trials) for p in read_payloads(store, task.run_names()))
    return after - before, _summary(trials, store, task)


def run_task(task: Task, store_path: str | None = None,
             prefix: tuple[RunPayload, ...] = ()) -> TaskResult:
    """Run ``task`` in this process and return everything its runs hold.

    Parameters
    ----------
    task : Task
        The task.
    store_path : str or None
        The campaign's store, when this process can write it; ``None`` runs the task in a
        temporary store of this process, seeded with ``prefix``.
    prefix : tuple of RunPayload
        What the campaign's store already holds of the task's runs (with ``store_path=None``).
    """
    start = time.perf_counter()
    if store_path is not None:
        with RunStore(store_path) as store:
            new, summary = execute_task(task, store)
            payloads = read_payloads(store, task.run_names())
    else:
        with tempfile.TemporaryDirectory(prefix="graspbo-task-") as directory:
            with RunStore(Path(directory) / "task.db") as store:
                write_payloads(store, prefix)
                new, summary = execute_task(task, store)
                payloads = read_payloads(store, task.run_names())
    return TaskResult(task, tuple(payloads), new, time.perf_counter() - start, summary)

