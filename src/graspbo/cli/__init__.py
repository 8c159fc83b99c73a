"""Command-line interface: ``graspbo COMMAND``. Commands parse, validate and print; no logic."""

from __future__ import annotations

import os
import sys

import typer
from typer._click.exceptions import NoArgsIsHelpError
from typer._click.exceptions import UsageError as ClickUsageError

from graspbo import __version__
from graspbo.cli import (  # noqa: F401  (importing a command module registers its commands)
    campaign,
    capability_map,
    dashboard,
    demo,
    fit_weights,
    optimize,
    report,
    robots,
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

    Bad usage (an unknown option, a value of the wrong type, a choice not offered) ends the
    command with one line on stderr and exit code 2. An unexpected exception ends it with one
    line on stderr and exit code 1; set ``GRASPBO_DEBUG=1`` to see the traceback instead.
    """
    try:
        code = app(standalone_mode=False)
    except NoArgsIsHelpError:
        sys.exit(2)  # typer printed the help while raising it
    except ClickUsageError as error:
        message = " ".join(error.format_message().replace("Value error, ", "").split())
        typer.echo(f"graspbo: error: {message}", err=True)
        sys.exit(error.exit_code)
    except typer.Abort:
        typer.echo("graspbo: aborted", err=True)
        sys.exit(1)
    except Exception as error:  # a failure, not bad input
        if os.environ.get("GRASPBO_DEBUG"):
            raise
        typer.echo(f"graspbo: failed: {type(error).__name__}: {error}", err=True)
        sys.exit(1)
    sys.exit(code if isinstance(code, int) else 0)


__all__ = ["app", "main"]
