"""Command-line interface: ``graspbo COMMAND``. Commands parse, validate and print; no logic."""

from __future__ import annotations

import typer

from graspbo import __version__
from graspbo.cli import demo, optimize, runs  # noqa: F401  (registers the commands)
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
    """Console-script entry point."""
    app()


__all__ = ["app", "main"]
