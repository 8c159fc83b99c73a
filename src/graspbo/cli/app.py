"""The typer application every command module registers on."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="graspbo",
    help="Find robust grasps of unknown objects with Bayesian optimization.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


class UsageError(Exception):
    """Bad input from the user: reported as one line on stderr with exit code 2."""


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print ``message`` as one line on stderr and return the exit to raise."""
    typer.echo(f"graspbo: error: {message}", err=True)
    return typer.Exit(code)
