"""``graspbo demo``: a short grasp optimization of the default object, or the engine on Branin."""

from __future__ import annotations

import os
import time
from pathlib import Path

import typer
from rich.console import Console

from graspbo.cli.app import app, fail
from graspbo.cli.interruptions import interrupted
from graspbo.cli.optimize import (
    DEFAULT_LIFT_WORKERS,
    default_run_name,
    run_and_summarize,
    stdout_to_stderr,
)
from graspbo.cli.run_summary import summary_table
from graspbo.cli.tables import print_table
from graspbo.cli.ycb import fetch_and_report
from graspbo.ycb import DEFAULT_BASE_URL, MIRROR_ENV

#: Socket timeout of the demo's fetch of the YCB meshes, seconds: without a network it gives up
#: this fast (``graspbo ycb fetch`` waits :data:`graspbo.ycb.fetch.TIMEOUT`).
FETCH_TIMEOUT = 3.0


@app.command()
def demo(
    branin: bool = typer.Option(False, "--branin",
                                help="Run the BO engine alone on Branin instead of a grasp."),
    seed: int = typer.Option(0, min=0, help="Random seed of the run."),
    n_init: int = typer.Option(10, "--init", min=1, help="Initial design size."),
    iterations: int = typer.Option(20, min=0, help="Optimizer-proposed trials after the design."),
    out: Path = typer.Option(Path("out/demo"), help="Where the store and the pictures go."),
) -> None:
    """Optimize a grasp of the default object in the default mode with a short budget."""
    if branin:
        _branin(seed, n_init, iterations)
        return
    from graspbo.optimize import OptimizeConfig

    config = OptimizeConfig(n_init=n_init, iterations=iterations, seed=seed)
    console = Console()
    console.print(f"graspbo demo: {config.object} ({config.mode} mode, y_{config.objective}, "
                  f"{n_init} initial + {iterations} BO trials)")
    fetch_meshes(config.object)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise fail(f"cannot create {out}: {error.strerror}") from None
    name = default_run_name(config.object, config.mode, config.objective, seed)
    store = out / "runs.db"
    try:  # progress on stderr, the result on stdout
        with stdout_to_stderr():
            summary = run_and_summarize(config, store, name, False, Console(stderr=True),
                                        DEFAULT_LIFT_WORKERS)
    except KeyboardInterrupt:
        command = ["graspbo", "optimize", config.object, "--init", str(n_init),
                   "--iterations", str(iterations), "--seed", str(seed), "--store", str(store),
                   "--resume", name]
        raise interrupted(store, name, command) from None
    print_table(summary_table(summary), console)
    # whole lines: a wrapped command cannot be copied
    console.print("pictures: " + ", ".join(summary["files"][k] for k in ("best_grasp",
                                                                         "convergence")),
                  soft_wrap=True, highlight=False)
    console.print(f"answer: graspbo runs best {name} --store {store}", soft_wrap=True,
                  highlight=False)
    console.print(f"trials: graspbo runs show {name} --store {store}", soft_wrap=True,
                  highlight=False)


def fetch_meshes(name: str) -> None:
    """Fetch the paper's YCB meshes (``name``'s first) when the catalogue would approximate the
    YCB object ``name``: no ``$GRASPBO_YCB_DIR`` and not fetched yet.

    The files are verified and stored as ``graspbo ycb fetch`` stores them, from its mirror
    (``$GRASPBO_YCB_MIRROR``), with a socket timeout of :data:`FETCH_TIMEOUT`. When they cannot
    be fetched, one line on standard error says why and what the demo grasps instead.
    """
    from graspbo.sim.objects.catalogue import YCB_ENV
    from graspbo.ycb import OBJECTS, FetchError, fetch_dir, object_status

    root = fetch_dir()
    if name not in OBJECTS or os.environ.get(YCB_ENV) or not object_status(
            OBJECTS[name], root).missing:
        return
    chosen = [OBJECTS[name], *(obj for obj in OBJECTS.values() if obj.paper and obj.name != name)]
    try:
        fetch_and_report(chosen, root, os.environ.get(MIRROR_ENV, DEFAULT_BASE_URL),
                         FETCH_TIMEOUT)
    except FetchError as error:
        if object_status(OBJECTS[name], root).missing:
            instead = (f"using the built-in approximation of {name}; `graspbo ycb fetch` gets "
                       "the real mesh")
        else:
            instead = f"{name} is fetched; `graspbo ycb fetch` gets the others"
        typer.echo(f"cannot fetch the YCB meshes ({error}): {instead}", err=True)


def _branin(seed: int, n_init: int, iterations: int) -> None:
    """Minimize Branin (global minimum 0.397887) with the BO engine and print each step."""
    from graspbo.bo import BayesianOptimizer
    from graspbo.bo.testfunctions import BRANIN

    opt = BayesianOptimizer(BRANIN.space, n_init=n_init, seed=seed, direction="minimize")
    total = n_init + iterations
    typer.echo(f"Branin on [-5, 10] x [0, 15], {n_init} Sobol + {iterations} BO, seed {seed}")
    start = time.perf_counter()
    for i in range(1, total + 1):
        phase = opt.next_phase
        t0 = time.perf_counter()
        x = opt.ask()
        ask_s = time.perf_counter() - t0
        y = BRANIN(x)
        opt.tell(x, y)
        best = opt.best[1]
        typer.echo(f"{i:3d}/{total} {phase:4s} x=({x[0]:8.4f}, {x[1]:8.4f})  y={y:11.6f}  "
                   f"best={best:.6f}  regret={best - BRANIN.minimum:.2e}  ask={ask_s:.3f}s")
    x_best, y_best = opt.best
    typer.echo(f"best y={y_best:.6f} at x=({x_best[0]:.5f}, {x_best[1]:.5f}); global minimum "
               f"{BRANIN.minimum:.6f}; {time.perf_counter() - start:.1f} s")
