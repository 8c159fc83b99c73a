"""What a command stopped by Ctrl-C says: what its run has stored, and how to go on."""

from __future__ import annotations

import shlex
from pathlib import Path

import typer

#: Exit code of a command stopped by Ctrl-C (128 + SIGINT, as shells report it).
INTERRUPTED = 130


def resume_arguments(argv: list[str], name: str) -> list[str]:
    """``argv`` (a ``graspbo optimize`` command's arguments) with ``--name``/``--resume`` and
    their values replaced by ``--resume name``."""
    kept: list[str] = []
    skip = False
    for argument in argv:
        if skip:
            skip = False
            continue
        if argument in ("--name", "--resume"):
            skip = True
            continue
        if argument.startswith(("--name=", "--resume=")):
            continue
        kept.append(argument)
    return [*kept, "--resume", name]


def stored_text(store_path: Path, name: str) -> str | None:
    """``"12 trial(s)"`` stored by the run ``name``, with its check's lift attempts and its
    child runs' trials when it has any; ``None`` when the run was never stored."""
    from graspbo.store import ReadOnlyRunStore, RunNotFoundError, StoreError

    try:
        with ReadOnlyRunStore(store_path) as store:
            runs = [run for run in store.list_runs()
                    if run.name == name or run.name.startswith(f"{name}/")]
    except (RunNotFoundError, StoreError):
        return None
    own = [run for run in runs if run.name == name]
    if not own:
        return None
    text = f"{own[0].n_trials} trial(s)"
    checks = sum(run.n_trials for run in runs if run.config.get("kind") == "robustness")
    others = [run for run in runs[1:] if run.config.get("kind") != "robustness"]
    if checks:
        text += f" and {checks} lift attempt(s) of its check"
    if others:
        finished = sum(run.status == "finished" for run in others)
        text = (f"{len(others)} optimization(s) ({finished} finished, "
                f"{sum(run.n_trials for run in others)} trials)")
    return text


def interrupted(store_path: Path, name: str, command: list[str]) -> typer.Exit:
    """Print the one line of a run ``name`` stopped by Ctrl-C (what is stored, and
    ``command``, which continues it) and return the exit to raise."""
    stored = stored_text(store_path, name)
    if stored is None:
        line = f"interrupted before run {name!r} was stored; nothing to continue"
    else:
        line = (f"interrupted: run {name!r} has {stored} stored; continue it with: "
                + shlex.join(command))
    typer.echo(f"graspbo: {line}", err=True)
    return typer.Exit(INTERRUPTED)


__all__ = ["INTERRUPTED", "interrupted", "resume_arguments", "stored_text"]
