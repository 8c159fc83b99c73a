"""What a finished run reports: its answer, a lift test of it, pictures and a JSON summary."""

from __future__ import annotations

import json
import time
from collections import Counter
from pathlib import Path

import numpy as np

from graspbo.executor import Renders, object_rest
from graspbo.files import atomic_write
from graspbo.objective import GOOD_GRASP
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.answer import RunAnswer
from graspbo.optimize.checked_run import CheckedRun
from graspbo.optimize.cross_check import cross_check
from graspbo.optimize.loop import LoopResult
from graspbo.optimize.picture import captioned_png, grasp_caption
from graspbo.optimize.plots import convergence_data, render_convergence
from graspbo.optimize.problem import GraspProblem
from graspbo.optimize.strategy import PHASE_PREFIX
from graspbo.optimize.summary_record import RunSummary
from graspbo.outcome import INFEASIBLE_REASONS, GraspPose
from graspbo.store import TrialRecord
from graspbo.store.run_files import files_dir

# The run folder's convention belongs to the store (a rename or deletion moves the folder);
# the dashboard still imports it from here.


def first_trial_above(trials: list[TrialRecord], threshold: float = GOOD_GRASP) -> int | None:
    """Number (index, from 0) of the first trial whose y exceeded ``threshold``; None if never."""
    for trial in trials:
        if trial.y > threshold:
            return trial.index
    return None


def infeasible_counts(trials: list[TrialRecord]) -> dict[str, int]:
    """How many ``trials`` were infeasible poses (``Q_c = 0`` before any physics), by reason
    (:data:`~graspbo.outcome.INFEASIBLE_REASONS`), the most frequent first."""
    counts = Counter(t.failure for t in trials if t.failure in INFEASIBLE_REASONS)
    return {reason: count for reason, count in counts.most_common() if reason is not None}


def summarize(
    problem: GraspProblem, run: CheckedRun | LoopResult, out_dir: Path, *, store_path: Path,
) -> RunSummary:
    """Lift-test and render the run's answer, report the robustness check, plot convergence,
    write ``summary.json``.

    ``run`` is a run and its check (:func:`~graspbo.optimize.checked_run.run_and_check`), or a
    bare loop result (no check); with a check, the answer is the candidate that lifted most
    often, else the best-y trial (:class:`~graspbo.optimize.answer.RunAnswer`, the summary's
    ``answer``); it is the grasp lifted (``lift``, naming its ``trial``) and pictured.
    Returns the summary (the JSON object also written to
    ``out_dir / "summary.json"``).
    """
    checked = run if isinstance(run, CheckedRun) else CheckedRun(run, None)
    result, robustness = checked.result, checked.report
    config = problem.config
    out_dir.mkdir(parents=True, exist_ok=True)
    best = result.best
    chosen = RunAnswer.of(result.trials, robustness)
    answer = chosen.trial
    pose = _pose(problem, answer)
    start = time.perf_counter()
    lift = problem.executor.lift(pose) if config.lift_best else None
    lift_time = time.perf_counter() - start + checked.check_seconds
    other = (cross_check(config, pose, object_rest(problem.executor))
             if config.lift_best and config.cross_check else None)

    files: dict[str, str] = {}
    if isinstance(problem.executor, Renders):  # a robot's pictures are its cameras'
        picture = out_dir / "best_grasp.png"
        atomic_write(picture, captioned_png(problem.executor.render(pose, width=480, height=360),
                                            grasp_caption(config.object, answer)))
        files["best_grasp"] = str(picture)
    plot = render_convergence(
        convergence_data([t.y for t in result.trials], config.n_init, answer.index),
        out_dir / "convergence.png",
        title=f"{config.object}, {config.mode} mode, y_{config.objective} (seed {config.seed})",
    )
    files["convergence"] = str(plot)

    simulation = sum(t.timings.get("simulation", 0.0) for t in result.trials)
    optimizer = sum(t.timings.get("optimizer", 0.0) for t in result.trials)
    checks = sum(t.timings.get("checks", 0.0) for t in result.trials)
    phases: dict[str, float] = {}
    for trial in result.trials:
        for key, seconds in trial.timings.items():
            if key.startswith(PHASE_PREFIX):
                name = key.removeprefix(PHASE_PREFIX)
                phases[name] = phases.get(name, 0.0) + seconds
    components = {k: v for k, v in best.components.items() if k != "y"}
    summary: RunSummary = {
        "run": result.name,
        "store": str(store_path),
        "object": config.object,
        "object_source": problem.object_source,
        "mode": config.mode,
        "objective": config.objective,
        "strategy": config.strategy,
        "weights": list(config.weights),
        "seed": config.seed,
        "world": config.world.as_dict(),
        "best_y": best.y,
        "best_trial": best.index,
        "best_phase": best.phase,
        "best_components": components,
        "best_pose": best.pose,
        "lift_success": None if lift is None else lift.success,
        "lift": None if lift is None else {
            "trial": answer.index, "success": lift.success, "rise_m": lift.rise,
            "slip_m": lift.slip, "reason": lift.reason,
        },
        "answer": chosen.as_dict(),
        "answer_trial": answer.index,
        "answer_y": answer.y,
        "answer_pose": answer.pose,
        "answer_components": {k: v for k, v in answer.components.items() if k != "y"},
        "robustness": None if robustness is None else robustness.as_dict(),
        "cross_check": None if other is None else other.as_dict(),
        "extended_trials": checked.extended,
        "first_check": (None if checked.first_report is None
                        else checked.first_report.summary()),
        "n_trials": len(result.trials),
        "executions": executions_made(checked, lift is not None, config.executions),
        "infeasible_trials": infeasible_counts(result.trials),
        "resumed_trials": result.resumed_trials,
        "replayed_trials": result.replayed_trials,
        "first_trial_above_0_5": first_trial_above(result.trials),
        "simulation_time_s": simulation,
        "optimizer_time_s": optimizer,
        "optimizer_phases_s": phases,
        "check_time_s": checks,
        "optimizer_to_simulation": optimizer / simulation if simulation > 0 else None,
        "lift_time_s": lift_time,
        "cross_check_time_s": 0.0 if other is None else other.seconds,
        "wall_time_s": (simulation + optimizer + checks + lift_time
                        + (0.0 if other is None else other.seconds)),
        "files": files,
    }
    summary_path = out_dir / "summary.json"
    files["summary"] = str(summary_path)
    atomic_write(summary_path, json.dumps(summary, indent=2, sort_keys=True).encode())
    return summary


def executions_made(checked: CheckedRun, lifted: bool,
                    budget: int | None) -> dict[str, int | None]:
    """The grasps a run made: its trials, the check's lifts (each candidate's attempts, every
    check's together: a later check reuses the earlier one's), the lift test, all of them,
    and the execution budget (``None`` without one)."""
    report = checked.report
    check = 0 if report is None else sum(c.attempts for c in report.candidates)
    trials = len(checked.result.trials)
    return {"trials": trials, "check_lifts": check, "lift_test": int(lifted),
            "total": trials + check + int(lifted), "budget": budget}


def _pose(problem: GraspProblem, trial: TrialRecord) -> GraspPose:
    if trial.pose:
        return pose_from_dict(trial.pose)
    return problem.decode(np.asarray(trial.x, dtype=float))


def rename_in_summary(store_path: Path, old: str, new: str) -> None:
    """Make the ``summary.json`` of a run renamed from ``old`` to ``new`` (its folder already
    moved, :meth:`graspbo.store.RunStore.rename_run`) name the run and its files by the new
    name; nothing to do for a run without one."""
    path = files_dir(store_path, new) / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return  # no summary (a study, a campaign) or one this version cannot read
    summary["run"] = new
    moved = {}
    for label, file in (summary.get("files") or {}).items():
        where = Path(file)
        moved[label] = str(where.parent.with_name(new) / where.name
                           if where.parent.name == old else where)
    summary["files"] = moved
    atomic_write(path, json.dumps(summary, indent=2, sort_keys=True).encode())
