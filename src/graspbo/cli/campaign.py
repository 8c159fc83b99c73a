"""``graspbo campaign PRESET``: run one of the paper's experiments into a run store."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from graspbo.choices import Mode
from graspbo.cli.app import app, fail
from graspbo.cli.interruptions import interrupted
from graspbo.robots.catalogue import DEFAULT_ROBOT
from graspbo.world.spec import Engine

if TYPE_CHECKING:  # the experiments package is imported when the command runs
    from graspbo.experiments.campaign import Backend
    from graspbo.experiments.tasks import TaskResult

STORE_ENV = "GRASPBO_STORE"


def _objects(value: str | None) -> tuple[str, ...] | None:
    if value is None:
        return None
    names = tuple(name.strip() for name in value.split(",") if name.strip())
    if not names:
        raise ValueError("--objects must name at least one object (comma separated)")
    return names


def _line(result: TaskResult) -> str:
    task, summary = result.task, result.summary
    parts = [f"best y {summary['best_y']:.3f}"]
    if summary.get("best_y_simple") is not None:
        parts.append(f"y_simple {summary['best_y_simple']:.3f}")
    parts.append(f"{summary['n_trials']} trials")
    if "lift_real" in summary:
        parts.append(f"real lift {summary['lift_real']}")
    if "any_trial_lifts" in summary:
        parts.append("a trial lifts" if summary["any_trial_lifts"] else "no trial lifts")
    parts.append(f"{result.wall_time:.1f} s")
    return f"{task.run}: " + ", ".join(parts)


@app.command()
def campaign(
    preset: str = typer.Argument(..., help="ablation, objects, metrics, transfer or real."),
    reps: int | None = typer.Option(None, help="Optimizations per cell (default the paper's)."),
    init: int | None = typer.Option(None, help="Initial design size (default the paper's)."),
    iterations: int | None = typer.Option(None, help="BO trials (default the paper's)."),
    objects: str | None = typer.Option(None, help="Comma-separated objects (default the "
                                                  "paper's)."),
    mode: Mode | None = typer.Option(None, help="Run every cell in this mode."),
    store: Path = typer.Option(Path(os.environ.get(STORE_ENV, "runs.db")),
                               help=f"Run store (env {STORE_ENV})."),
    name: str | None = typer.Option(None, help="Campaign name (default from the preset and "
                                               "budget)."),
    workers: int = typer.Option(1, help="Local worker processes."),
    dask: str | None = typer.Option(None, help="Run on the Dask scheduler at this address."),
    engine: Engine = typer.Option("pybullet", help="The physics engine of every world of the "
                                                   "campaign."),
    robot: str = typer.Option(DEFAULT_ROBOT, help="The robot of every world of the campaign: "
                                                  "a built-in robot (graspbo robots list) or "
                                                  "a robot description file (.toml)."),
    seed: int = typer.Option(0, help="Campaign seed."),
    weights: str | None = typer.Option(None, help="real: Q_m weights w1,w2,w3,w4."),
    transfer: str | None = typer.Option(None, help="real: take the Q_m weights from this "
                                                   "stored transfer campaign's successes."),
    ycb_dir: Path | None = typer.Option(None, envvar="GRASPBO_YCB_DIR",
                                        help="Directory of the YCB models."),
    extend_budget: bool = typer.Option(False, "--extend-budget",
                                       help="Resume a stored campaign with more --reps than "
                                            "it has: store the new number and run them."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress output."),
) -> None:
    """Run the paper's experiment PRESET; finished optimizations are skipped, partial resumed.

    Resuming with another budget is refused in one line before any work, unless it is more
    repetitions per cell and --extend-budget is given.
    """
    from graspbo.experiments import CampaignConflictError, CampaignSpec, run_campaign
    from graspbo.experiments.presets import PRESETS
    from graspbo.optimize.heartbeat import owned_run
    from graspbo.store import StoreError

    if preset not in PRESETS:
        raise fail(f"unknown preset {preset!r}; choose one of {', '.join(PRESETS)}")
    if workers < 1:
        raise fail(f"--workers must be >= 1, got {workers}")
    if dask is not None and workers != 1:
        raise fail("give either --workers or --dask, not both")
    try:
        chosen = _weights(preset, weights, transfer, store)
        spec = CampaignSpec(preset, name=name, seed=seed, reps=reps, n_init=init,
                            iterations=iterations, objects=_objects(objects), mode=mode,
                            weights=chosen, ycb_dir=None if ycb_dir is None else str(ycb_dir),
                            engine=engine, robot=robot)
        backend = _backend(workers, dask)
    except (ValueError, StoreError) as error:
        raise fail(str(error)) from None
    except ImportError as error:
        raise fail(str(error), code=1) from None

    console = Console(stderr=True, quiet=quiet)
    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(),
                        MofNCompleteColumn(), TimeElapsedColumn(), console=console,
                        disable=quiet)
    bar = progress.add_task(spec.campaign_name, total=None)

    def on_plan(total: int, skipped: int) -> None:
        ownership.start()  # the campaign's run is open: it is ours, and
        progress.start()  # no bar before a refusal
        progress.update(bar, total=total, completed=skipped)
        if skipped:
            console.print(f"{skipped} of {total} optimizations already finished: skipped",
                          soft_wrap=True, markup=False, highlight=False)

    def on_result(result: TaskResult, done: int, total: int) -> None:
        progress.console.print(_line(result), soft_wrap=True, markup=False, highlight=False)
        progress.update(bar, completed=done)

    try:
        with owned_run(store, spec.campaign_name) as ownership:
            report = run_campaign(spec, store, backend=backend, on_result=on_result,
                                  on_plan=on_plan, extend_budget=extend_budget)
    except KeyboardInterrupt:
        progress.stop()
        # the same command continues: finished optimizations are skipped, partial resumed
        raise interrupted(store, spec.campaign_name, ["graspbo", *sys.argv[1:]]) from None
    except (CampaignConflictError, StoreError) as error:
        raise fail(str(error)) from None
    except (ConnectionError, OSError) as error:
        raise fail(str(error), code=1) from None
    finally:
        progress.stop()
    console.print(f"campaign {report.name}: {len(report.results)} optimizations run, "
                  f"{report.skipped} skipped, {report.wall_time:.1f} s; store {store}",
                  soft_wrap=True, markup=False, highlight=False)


def _weights(preset: str, weights: str | None, transfer: str | None,
             store: Path) -> tuple[float, float, float, float] | None:
    if preset != "real":
        if weights is not None or transfer is not None:
            raise ValueError("--weights and --transfer apply to the real preset only")
        return None
    if weights is not None and transfer is not None:
        raise ValueError("give either --weights or --transfer, not both")
    if weights is not None:
        from graspbo.grasp import QualityWeights

        parsed = QualityWeights.parse(weights)
        return (parsed.iso, parsed.eps, parsed.vol, parsed.uni)
    if transfer is not None:
        from graspbo.experiments.results import transfer_weights
        from graspbo.store import RunStore

        if not store.exists():
            raise ValueError(f"run store {store} does not exist (needed for --transfer)")
        with RunStore(store) as opened:
            return transfer_weights(opened, transfer)
    return None


def _backend(workers: int, dask: str | None) -> Backend:
    from graspbo.experiments import LocalPoolBackend, SerialBackend

    if dask is not None:
        from graspbo.experiments.dask_backend import DaskBackend

        return DaskBackend(dask)
    return SerialBackend() if workers == 1 else LocalPoolBackend(workers)
