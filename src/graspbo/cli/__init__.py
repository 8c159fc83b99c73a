"""Command-line interface: ``graspbo COMMAND``. Commands parse, validate and print; no logic."""

from __future__ import annotations

import os
import sys

import typer

from graspbo import __version__
from graspbo.cli import (  # noqa: F401  (importing a command module registers its commands)
    campaign,
    capability_map,
    dashboard,
    demo,
    optimize,
    report,
    runs,
    serve,
    ycb,
)
from graspbo.cli.app import app


def _version(value: bool) -> None:
    if value:
        typer.echo(f"graspbo {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Find robust grasps of unknown objects with Bayesian optimization."""


def main() -> None:
    """Console-script entry point.

    An unexpected exception ends the command with one line on stderr and exit code 1; set
    ``GRASPBO_DEBUG=1`` to see the traceback instead.
    """
    if os.environ.get("GRASPBO_DEBUG"):
        app()
        return
    try:
        app()
    except Exception as error:  # a failure, not bad input (typer exits 2 for that itself)
        typer.echo(f"graspbo: failed: {type(error).__name__}: {error}", err=True)
        sys.exit(1)


__all__ = ["app", "main"]
