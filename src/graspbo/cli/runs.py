"""``graspbo runs list|show|best|export|delete|rename``: look into a run store, and delete or
rename whole runs.

``delete`` and ``rename`` ask a read-only handle first what the change would do or why it is
refused, and open the store for writing only to make it: a refused change leaves even a store
of an older schema byte for byte as it was (opening it for writing upgrades it).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import typer
from rich.console import Console
from rich.table import Table

from graspbo.cli.app import app, command_app, fail
from graspbo.cli.optimize import STORE_ENV
from graspbo.cli.tables import print_table

if TYPE_CHECKING:
    from graspbo.store import RunRecord, RunStore

runs_app = command_app(help="List, show, export, delete and rename the runs of a store, "
                            "and give a run's answer.")
app.add_typer(runs_app, name="runs")

_STORE = typer.Option(Path("runs.db"), envvar=STORE_ENV, help="Run store (SQLite).")


def _open(store: Path):
    from graspbo.store import ReadOnlyRunStore, StoreError

    if not store.is_file():
        raise fail(f"no run store at {store}")
    try:
        return ReadOnlyRunStore(store)
    except StoreError as error:
        raise fail(str(error)) from None


@runs_app.command("list")
def list_runs(
    store: Path = _STORE,
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """One line per run: name, state (a running run whose process is gone is "interrupted"
    or "stale"), trials, best y, object, creation time."""
    with _open(store) as opened:
        rows = []
        for run in opened.list_runs():
            ys = [t.y for t in opened.trials(run.name)]
            rows.append({**run.as_dict(), "best_y": max(ys) if ys else None})
    if output_format == "json":
        typer.echo(json.dumps(rows, sort_keys=True))
        return
    table = Table(title=f"runs in {store}")
    for column in ("name", "state", "trials", "best y", "object", "created"):
        table.add_column(column)
    for row in rows:
        best = "-" if row["best_y"] is None else f"{row['best_y']:.4f}"
        table.add_row(row["name"], row["state_text"], str(row["n_trials"]), best,
                      _object(row["config"]), _time(row["created"]))
    print_table(table)


def _object(config: dict) -> str:
    """The object a run grasps, by name (a file by its file name); empty for other runs."""
    name = config.get("object")
    return Path(name).name if isinstance(name, str) else ""


def _time(iso: str) -> str:
    """A stored UTC time as people read it: ``2026-12-24 01:02:03``."""
    return iso[:19].replace("T", " ")


@runs_app.command("best")
def best_of_run(
    name: str = typer.Argument(..., help="Run name."),
    store: Path = _STORE,
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """The run's answer, the grasp to execute: the robustness check's (most lifts), or the
    best-y trial for a run without a finished check, saying which."""
    from graspbo.cli.run_summary import answer_text, pose_rows
    from graspbo.optimize.answer import run_answer
    from graspbo.store import RunNotFoundError

    with _open(store) as opened:
        try:
            answer = run_answer(opened, name).as_dict()
        except (RunNotFoundError, ValueError) as error:
            raise fail(str(error)) from None
    if output_format == "json":
        typer.echo(json.dumps(answer, sort_keys=True))
        return
    table = Table(title=f"answer of run {name}", show_header=False)
    table.add_column("quantity", style="bold")
    table.add_column("value")
    table.add_row("answer", answer_text(answer))
    for row in pose_rows(answer["pose"]):
        table.add_row(*row)
    if answer["perturbation"]:
        table.add_row("  checked under", answer["perturbation"])
    best = answer["best_y"]
    if best["trial"] != answer["trial"]:
        table.add_row("best y", f"{best['y']:.4f} (trial #{best['trial']}, {best['phase']}): "
                                "the highest y, not the answer")
    print_table(table)


@runs_app.command("show")
def show_run(
    name: str = typer.Argument(..., help="Run name."),
    store: Path = _STORE,
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """A run's settings and every trial with its main components."""
    from graspbo.store import RunNotFoundError

    with _open(store) as opened:
        try:
            run, trials = opened.get_run(name), opened.trials(name)
        except RunNotFoundError as error:
            raise fail(str(error)) from None
    if output_format == "json":
        typer.echo(json.dumps({**run.as_dict(), "trials": [t.as_dict() for t in trials]},
                              sort_keys=True))
        return
    console = Console()
    console.print(f"[bold]{run.name}[/bold]: {run.status}, {run.n_trials} trials, "
                  f"created {run.created}, graspbo {run.code_version}")
    console.print(json.dumps(run.config, sort_keys=True))
    table = Table()
    keys = ("Q_c", "Q_f", "Q_m", "AR", "CR", "n_j", "n_c")
    for column in ("#", "phase", "y", *keys, "failure"):
        table.add_column(column)
    for trial in trials:
        cells = [_cell(trial.components.get(k)) for k in keys]
        table.add_row(str(trial.index), trial.phase, f"{trial.y:.4f}", *cells,
                      trial.failure or "")
    print_table(table, console)


def _cell(value: object) -> str:
    if isinstance(value, bool) or value is None:
        return str(value) if value is not None else ""
    return f"{value:.3f}" if isinstance(value, float) else str(value)


@runs_app.command("export")
def export_runs(
    names: list[str] | None = typer.Argument(None, help="Runs to export (default all)."),
    store: Path = _STORE,
    output_format: Literal["csv", "json"] = typer.Option("csv", "--format",
                                                        help="CSV or JSON."),
    out: Path | None = typer.Option(None, help="Output file (default standard output)."),
) -> None:
    """Every trial with every component, as CSV (one column per value) or JSON."""
    from graspbo.store import RunNotFoundError

    if out is not None and not out.parent.is_dir():
        raise fail(f"--out {out}: the folder {out.parent} does not exist")
    if out is not None and out.is_dir():
        raise fail(f"--out {out} is a folder; give a file name")
    with _open(store) as opened:
        export = opened.export_csv if output_format == "csv" else opened.export_json
        try:
            export(sys.stdout if out is None else out, names or None)
        except RunNotFoundError as error:
            raise fail(str(error)) from None
        except OSError as error:
            raise fail(f"cannot write {out}: {error.strerror or error}") from None


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'' if n == 1 else 's'}"


def _run_and_children(name: str, n_runs: int) -> str:
    """``run 'X'``, or ``run 'X' and 2 child runs``."""
    children = f" and {_count(n_runs - 1, 'child run')}" if n_runs > 1 else ""
    return f"run {name!r}{children}"


def _describe(runs: list[RunRecord]) -> str:
    """``run 'X' (12 trials)``, or ``run 'X' and 2 child runs (40 trials)``."""
    trials = sum(run.n_trials for run in runs)
    return f"{_run_and_children(runs[0].name, len(runs))} ({_count(trials, 'trial')})"


def _writable(store: Path) -> RunStore:
    from graspbo.store import RunStore, StoreError

    try:
        return RunStore(store)
    except StoreError as error:
        raise fail(str(error)) from None


_FORCE = typer.Option(False, "--force",
                      help="Act on a run still running too (a crashed run stays running).")


@runs_app.command("delete")
def delete_run(
    name: str = typer.Argument(..., help="Run name."),
    store: Path = _STORE,
    recursive: bool = typer.Option(False, "--recursive",
                                   help="Also delete its child runs (NAME/...)."),
    force: bool = _FORCE,
    yes: bool = typer.Option(False, "--yes", "-y", help="Delete without asking."),
) -> None:
    """Delete a run with its trials, pending trials, sessions and folder of files.

    Its own robustness check and lift tests (NAME/robustness, NAME/lift-*) go with it; a run
    with other child runs (a campaign's optimizations) needs --recursive, a running run
    --force; refused, nothing changes.
    """
    from graspbo.store import StoreError

    with _open(store) as opened:
        try:
            doomed = opened.deletion(name, recursive=recursive, force=force)
        except StoreError as error:
            raise fail(str(error)) from None
    if not yes and not typer.confirm(f"delete {_describe(doomed)} from {store}?"):
        raise fail("nothing deleted", code=1)
    with _writable(store) as writable:
        try:
            writable.delete_run(name, recursive=recursive, force=force)
        except StoreError as error:
            raise fail(str(error)) from None
    typer.echo(f"deleted {_describe(doomed)}")


@runs_app.command("rename")
def rename_run(
    old: str = typer.Argument(..., help="Run name."),
    new: str = typer.Argument(..., help="New name (letters, digits, '_', '.', '-')."),
    store: Path = _STORE,
    force: bool = _FORCE,
) -> None:
    """Rename a run with its child runs (OLD/... becomes NEW/...) and its folder of files
    (its summary.json then names the new run and paths)."""
    from graspbo.optimize.summary import rename_in_summary
    from graspbo.store import StoreError

    with _open(store) as opened:
        try:
            moves = opened.renaming(old, new, force=force)
        except (StoreError, ValueError) as error:
            raise fail(str(error)) from None
    with _writable(store) as writable:
        try:
            writable.rename_run(old, new, force=force)
        except (StoreError, ValueError) as error:
            raise fail(str(error)) from None
    rename_in_summary(store, old, new)
    typer.echo(f"renamed {_run_and_children(old, len(moves))} to {new!r}")
