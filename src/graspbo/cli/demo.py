"""``graspbo demo``: Bayesian optimization of the Branin function, one line per iteration."""

from __future__ import annotations

import time

import typer

from graspbo.cli.app import app, fail


@app.command()
def demo(
    seed: int = typer.Option(0, min=0, help="Random seed of the run."),
    n_init: int = typer.Option(20, "--n-init", min=1, help="Sobol points before BO starts."),
    iterations: int = typer.Option(50, min=0, help="BO iterations after the initial design."),
    hyperparameters: str = typer.Option(
        "mcmc", help="Hyperparameter learning: mcmc (slice sampling), map or ml2."
    ),
) -> None:
    """Minimize Branin (global minimum 0.397887) with the BO engine and print each step."""
    from graspbo.bo import BayesianOptimizer
    from graspbo.bo.testfunctions import BRANIN

    try:
        opt = BayesianOptimizer(BRANIN.space, n_init=n_init, seed=seed, direction="minimize",
                                hyperparameters=hyperparameters)
    except ValueError as exc:
        raise fail(str(exc)) from None
    total = n_init + iterations
    typer.echo(f"Branin on [-5, 10] x [0, 15], {n_init} Sobol + {iterations} BO "
               f"({hyperparameters}), seed {seed}")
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
