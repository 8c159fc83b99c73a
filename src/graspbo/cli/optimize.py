"""``graspbo optimize OBJECT``: find a robust grasp of one object and show it."""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import typer
from rich.console import Console

from graspbo.choices import (
    DEFAULT_ITERATIONS,
    DEFAULT_N_INIT,
    CheckTest,
    ContactCount,
    Mode,
    ObjectiveKind,
    OptimizerKind,
    QualityTerm,
    SensingKind,
    SpaceKind,
    Strategy,
)
from graspbo.cli.app import app, fail
from graspbo.cli.interruptions import interrupted, resume_arguments
from graspbo.cli.optimize_options import (
    budget_option,
    parse_object_pose,
    parse_weights,
    stored_config,
    stored_weights,
)
from graspbo.cli.optimize_progress import (
    announce_builds,
    check_caption,
    progress_bars,
    reach_warning,
    replay_warning,
)
from graspbo.cli.run_summary import summary_table
from graspbo.cli.tables import print_table
from graspbo.robots.catalogue import DEFAULT_ROBOT
from graspbo.store import StoreError
from graspbo.store.names import check_run_name, safe_name_part
from graspbo.world.spec import Engine

if TYPE_CHECKING:  # the optimize package is imported when a command runs
    from graspbo.optimize.summary_record import RunSummary


STORE_ENV = "GRASPBO_STORE"
#: Processes the robustness check lifts in by default: the cores this process may run on, at
#: most four (a check makes 25 lifts of about half a second; more workers would spend their
#: start-up, about a second each, on few lifts).
_USABLE_CORES = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                 else os.cpu_count() or 1)
DEFAULT_LIFT_WORKERS = max(1, min(4, _USABLE_CORES))


@contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Send everything written to file descriptor 1 (C libraries included) to stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def default_run_name(object_name: str, mode: str, objective: str, seed: int) -> str:
    """A fresh run name: what was optimized, and when (a name :func:`check_run_name` accepts)."""
    stem = Path(object_name).stem if os.sep in object_name else object_name
    stamp = datetime.now(UTC).strftime("%Y%m%d-%H%M%S")
    return f"{safe_name_part(stem)}-{mode}-{objective}-s{seed}-{stamp}"


@app.command()
def optimize(
    object_name: str = typer.Argument(..., metavar="OBJECT",
                                      help="Catalogue name, or a path to a URDF or mesh file."),
    mode: Mode = typer.Option("arm", help="free (floating hand) or arm (hand on the 7-DoF arm)."),
    robot: str = typer.Option(DEFAULT_ROBOT, help="A built-in robot (graspbo robots list) or a "
                                                  "robot description file (.toml)."),
    engine: Engine = typer.Option("pybullet", help="The physics engine of the world."),
    objective: ObjectiveKind = typer.Option("gr", help="Evaluation function."),
    metric: QualityTerm | None = typer.Option(None, help="A single metric (weight 1); sup: the "
                                                         "gravity support (not the paper's)."),
    weights: str | None = typer.Option(None, help="Q_m weights w1,w2,w3,w4 (iso,eps,vol,uni) "
                                                  "and optionally w5 (sup), or @FILE holding "
                                                  "that line (fit-weights). Default: weights "
                                                  "learned from lifts (mostly uni and sup); "
                                                  "the paper's w2 = 1 with --strategy paper."),
    init: int | None = typer.Option(None, help=f"Initial design size (default {DEFAULT_N_INIT}; "
                                               "a resumed run's own)."),
    iterations: int | None = typer.Option(None, help="Optimizer-proposed trials after the "
                                                     f"design (default {DEFAULT_ITERATIONS}; "
                                                     "a resumed run's own)."),
    executions: int | None = typer.Option(None, help="Execution budget: trials, the "
                                                     "check's lifts and the lift test "
                                                     "together make at most this many grasps "
                                                     "(the split measured in "
                                                     "docs/bench_executions.md)."),
    extend_budget: bool = typer.Option(False, "--extend-budget",
                                       help="With --resume: grow the run to the --iterations "
                                            "given (stored as its new budget), finished or "
                                            "not."),
    seed: int = typer.Option(0, help="Seed of the optimization."),
    sensing: SensingKind = typer.Option("ideal", help="Contacts from the simulator (ideal) or "
                                                      "the taxels (tactile)."),
    stiffness: float | None = typer.Option(None, help="Finger stiffness above 0 and at most 2: "
                                                      "N·m/rad on CLASH, a multiplier of a "
                                                      "described hand's stiffnesses."),
    space: SpaceKind = typer.Option("pose", help="pose (x, y, z, roll) or pose+stiffness."),
    optimizer: OptimizerKind = typer.Option("bo", help="Bayesian optimization or a baseline."),
    store: Path = typer.Option(Path("runs.db"), envvar=STORE_ENV, help="Run store (SQLite)."),
    name: str | None = typer.Option(None, help="Name of the new run: letters, digits, _ . -"),
    resume: str | None = typer.Option(None, help="Continue (or start) the run of this name."),
    ycb_dir: Path | None = typer.Option(None, envvar="GRASPBO_YCB_DIR",
                                        help="Directory of YCB models."),
    scale: float = typer.Option(1.0, help="Uniform scale of the object (0.001: mm to m)."),
    object_pose: str = typer.Option("0,0,0", help="Where the object is put on the table: "
                                                  "x,y (metres),yaw (radians)."),
    contact_count: ContactCount = typer.Option("taxels", help="What n_c of the Contact Reward "
                                                              "counts."),
    robustness: int | None = typer.Option(None, help="Perturbed lift attempts of each of the "
                                                     "best grasps after the run (default 5; "
                                                     "0: no check)."),
    candidates: int | None = typer.Option(None, help="How many of the best distinct grasps "
                                                     "the robustness check lifts (default "
                                                     "5)."),
    check: CheckTest = typer.Option("lift", help="What the robustness check makes of each "
                                                 "attempt: lift, or lift and carry (transport)."),
    extend: int | None = typer.Option(None, help="More trials (at most the budget), once, "
                                                 "when the check's answer does not lift in "
                                                 "every attempt; then a new check (default "
                                                 "0: never)."),
    workers: int = typer.Option(DEFAULT_LIFT_WORKERS,
                                help="Processes the robustness check lifts in, this one "
                                     "included (each with its own copy of the world; the same "
                                     "answer, sooner)."),
    strategy: Strategy = typer.Option("graspbo", help="graspbo (skip poses the feasibility check "
                                                 "rejects, start near the surface), robust "
                                                 "(the same with unscented EI over the pose "
                                                 "error) or paper (plain BO: an infeasible "
                                                 "pose costs a trial)."),
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
    no_lift: bool = typer.Option(False, "--no-lift", help="Skip the lift test of the best grasp."),
    no_cross_check: bool = typer.Option(False, "--no-cross-check",
                                        help="Check in the run's physics engine only (by "
                                             "default the check's candidates are lifted in "
                                             "the other engine too, the answer is the one of "
                                             "most lifts in both, and it is lifted there "
                                             "again at fresh placements)."),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="No progress output."),
) -> None:
    """Optimize a grasp of OBJECT and report the best one (table, pictures, JSON)."""
    from graspbo.optimize import OptimizeConfig
    from graspbo.optimize.config import for_executions
    from graspbo.optimize.loop import budget_conflict, resume_conflict

    if name is not None and resume is not None:
        raise fail("give either --name (a new run) or --resume (an existing run), not both")
    if workers < 1:
        raise fail(f"--workers must be at least 1, got {workers}")
    try:
        if name is not None:
            check_run_name(name, "--name")
        stored = None
        if resume is not None:
            check_run_name(resume, "--resume")
            stored = stored_config(store, resume)
        if extend_budget and resume is None:
            raise ValueError("--extend-budget grows a stored run: give it with --resume NAME")
        chosen = parse_weights(metric, weights) or stored_weights(stored)
        fields: dict[str, Any] = dict(
            object=str(object_name), mode=mode, objective=objective, weights=chosen,
            seed=seed, sensing=sensing, stiffness=stiffness, space=space, optimizer=optimizer,
            ycb_dir=None if ycb_dir is None else str(ycb_dir), lift_best=not no_lift,
            scale=scale, object_pose=parse_object_pose(object_pose),
            contact_count=contact_count, strategy=strategy, engine=engine,
            cross_check=not no_cross_check, check_test=check, robot=robot,
        )
        budget_source = "--executions"
        if executions is None and stored is not None and stored.get("executions") is not None:
            executions = stored["executions"]
            budget_source = f"run {resume!r} has an execution budget ({executions}), which"
        if executions is not None:
            set_too = [flag for flag, value in (("--init", init), ("--iterations", iterations),
                                                ("--robustness", robustness),
                                                ("--candidates", candidates),
                                                ("--extend", extend)) if value is not None]
            if set_too:
                raise ValueError(f"{budget_source} splits the budget itself: leave out "
                                 f"{', '.join(set_too)}")
            config = for_executions(executions, **fields)
        else:
            options = {"robustness_attempts": robustness, "robustness_candidates": candidates,
                       "robustness_extension": extend}
            given: dict[str, Any] = {key: value for key, value in options.items()
                                     if value is not None}  # the rest: the config's defaults
            config = OptimizeConfig(
                n_init=budget_option(init, stored, "n_init", DEFAULT_N_INIT),
                iterations=budget_option(iterations, stored, "iterations", DEFAULT_ITERATIONS),
                **given, **fields)
    except ValueError as error:
        raise fail(str(error)) from None
    grow = False
    if resume is not None and stored is not None:  # refused before the world is built
        conflict = (resume_conflict(resume, stored, config)
                    or budget_conflict(resume, stored, config, extend=extend_budget))
        if conflict is not None:
            raise fail(conflict)
        grow = extend_budget and config.iterations != stored.get("iterations")
    if name is not None and stored_config(store, name) is not None:  # before the world is built
        raise fail(f"run {name!r} already exists in {store}; choose another --name, or "
                   f"--resume {name} to continue it")
    _check_object(config)
    run_name = resume or name or default_run_name(config.object, mode, objective, seed)
    console = Console(stderr=True, quiet=quiet)  # progress and warnings: stdout is the result
    try:
        with stdout_to_stderr():  # keep stdout for the result (pybullet prints there)
            summary = run_and_summarize(config, store, run_name, resume is not None, console,
                                        workers, grow=grow)
    except KeyboardInterrupt:
        command = ["graspbo", *resume_arguments(sys.argv[1:], run_name)]
        raise interrupted(store, run_name, command) from None
    if output_format == "json":
        typer.echo(json.dumps(summary, sort_keys=True))
    else:
        print_table(summary_table(summary))
        for label, path in summary["files"].items():
            typer.echo(f"{label}: {path}")


def _check_object(config) -> None:
    from graspbo.sim.objects import ObjectNotFoundError
    from graspbo.sim.objects.catalogue import load_object

    try:  # a bare mesh is checked (graspbo.sim.objects.meshes.solid_problem) and decomposed
        load_object(config.object, ycb_dir=config.ycb_dir)
    except (ObjectNotFoundError, FileNotFoundError, ValueError) as error:
        raise fail(str(error).splitlines()[0]) from None


def run_and_summarize(
    config, store_path: Path, run_name: str, resume: bool, console: Console,
    lift_workers: int = 1, *, grow: bool = False,
) -> RunSummary:
    """Run (or resume) the optimization, then lift-test (the robustness check's lifts in
    ``lift_workers`` processes) and render its answer. With ``grow``, the resumed run's
    budget becomes ``config``'s first (:func:`graspbo.optimize.loop.grow_budget`)."""
    from graspbo.optimize import GraspProblem, RunConflictError, run_and_check, summarize
    from graspbo.optimize.heartbeat import owned_run
    from graspbo.optimize.loop import grow_budget
    from graspbo.sim.objects import ObjectNotFoundError, ObjectPlacementError
    from graspbo.store import RunStore
    from graspbo.store.run_files import files_dir

    started = time.perf_counter()
    with announce_builds(console):
        try:
            problem = GraspProblem(config)
        except (ObjectNotFoundError, ObjectPlacementError) as error:
            raise fail(str(error)) from None
        except ValueError as error:  # a world the engine does not build (the arm in MuJoCo)
            raise fail(str(error).splitlines()[0]) from None
    with problem:
        try:
            store = RunStore(store_path)  # opened once the world stands: nothing written before
        except StoreError as error:
            raise fail(str(error)) from None
        with store, progress_bars(console) as progress:
            if problem.size_warning is not None:
                Console(stderr=True).print(f"warning: {problem.size_warning}",
                                           highlight=False)
            task = progress.add_task("optimizing", total=config.n_trials, y="", best="")

            def report(trial, best, total) -> None:
                ownership.start()
                parts = ", ".join(f"{k}={best.components[k]:.3f}"
                                  for k in ("Q_m", "AR", "CR") if k in best.components)
                progress.update(task, completed=trial.index + 1, total=total,
                                y=f"y {trial.y:.3f}", best=f"best {best.y:.3f} ({parts})")

            def on_replay(done: int, stored: int) -> None:
                ownership.start()
                # a resumed run first asks again for its stored trials (no physics)
                progress.update(task, completed=done, y="replaying",
                                best=f"{done}/{stored} stored")

            on_check_attempt = None
            if config.lift_best and config.robustness_attempts > 0:
                both = 2 if config.cross_check and config.check_test == "lift" else 1
                checking = progress.add_task(
                    "checking",
                    total=config.robustness_candidates * config.robustness_attempts * both,
                    start=False, y="", best=check_caption(config.robustness_attempts,
                                                          config.robustness_candidates, both))

                def on_check_attempt(done: int, planned: int, worlds: int) -> None:
                    ownership.start()
                    progress.start_task(checking)  # its clock starts with the first lift
                    # fewer may have closed; with the other engine, each is lifted twice over
                    grasps = planned // (config.robustness_attempts * worlds)
                    progress.update(checking, completed=done, total=planned,
                                    best=check_caption(config.robustness_attempts, grasps,
                                                       worlds))

            try:
                with owned_run(store_path, run_name) as ownership:
                    if grow:
                        grow_budget(store, run_name, config)
                        ownership.start()
                    checked = run_and_check(problem, store, run_name, resume=resume,
                                            on_trial=report, on_check_attempt=on_check_attempt,
                                            on_replay=on_replay, lift_workers=lift_workers,
                                            on_open=ownership.start)
            except RunConflictError as error:
                raise fail(str(error)) from None
            parted = replay_warning(checked.result.resumed_trials,
                                    checked.result.replayed_trials)
            if parted is not None:
                Console(stderr=True).print(f"warning: {parted}", highlight=False)
            summary = summarize(problem, checked, files_dir(store_path, run_name),
                                store_path=store_path)
            unreachable = reach_warning(summary)
            if unreachable is not None:
                Console(stderr=True).print(f"warning: {unreachable}", highlight=False)
        summary["command_wall_time_s"] = time.perf_counter() - started
    return summary
