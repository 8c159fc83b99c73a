"""``graspbo report STORE``: the paper's tables and figures from the campaigns in a store."""

from __future__ import annotations

from pathlib import Path

import typer

from graspbo.cli.app import app, fail


@app.command()
def report(
    store: Path = typer.Argument(..., help="Run store holding the campaigns."),
    campaign: list[str] | None = typer.Option(None, "--campaign",
                                              help="Campaign to report (repeatable; default "
                                                   "all)."),
    out: Path = typer.Option(..., "--out", help="Directory for results.md and its figures."),
    gallery: bool = typer.Option(True, help="Render the best grasps from the simulator."),
) -> None:
    """Write OUT/results.md: each table cell "ours (paper)", convergence plots, galleries.

    A preset run in both engines (`graspbo campaign PRESET` and the same with --engine mujoco,
    into one store) gets one section: cells "PyBullet / MuJoCo (paper)", each paper claim's
    verdict in each engine and both together, summed up near the top.

    A refusal (no such store or campaign, an OUT that cannot be written) is one line, exit 2,
    with nothing written; the report is drawn aside and moved into OUT only when whole.
    """
    from graspbo.experiments.report import write_report
    from graspbo.store import StoreError

    if not store.exists():
        raise fail(f"run store {store} does not exist")
    if not store.is_file():
        raise fail(f"run store {store} is not a file")
    try:
        path = write_report(store, out, campaigns=campaign or None, gallery=gallery)
    except (ValueError, StoreError) as error:
        raise fail(str(error)) from None
    except OSError as error:  # after the checks: the disk, not the input
        raise fail(f"cannot write the report to {out}: {error}", code=1) from None
    typer.echo(str(path))
