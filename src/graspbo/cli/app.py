"""The typer application every command module registers on."""

from __future__ import annotations

from typing import Any

import typer
from typer.core import TyperCommand, TyperGroup, TyperOption


def _without_flag_types(params: list[Any]) -> list[Any]:
    """``params`` with the value type of flags (``--quiet``, ``--help``) hidden from the help:
    a flag takes no value, so typer's ``<bool>`` there would only mislead."""
    for param in params:
        if isinstance(param, TyperOption) and param.is_flag and param.metavar is None:
            param.metavar = ""
    return params


class Command(TyperCommand):
    """A command whose help shows no ``<bool>`` for flags."""

    def get_params(self, ctx: Any) -> list[Any]:
        """The command's parameters, flags without a value type (see the module)."""
        return _without_flag_types(super().get_params(ctx))


class Group(TyperGroup):
    """A command group whose help shows no ``<bool>`` for flags."""

    def get_params(self, ctx: Any) -> list[Any]:
        """The group's parameters, flags without a value type (see the module)."""
        return _without_flag_types(super().get_params(ctx))


class App(typer.Typer):
    """A typer application whose commands are :class:`Command` and groups :class:`Group`."""

    def command(self, *args: Any, **kwargs: Any) -> Any:
        """Register a command (as :meth:`typer.Typer.command`), of class :class:`Command`."""
        kwargs.setdefault("cls", Command)
        return super().command(*args, **kwargs)


def command_app(**settings: Any) -> App:
    """A typer application (or sub-application) with graspbo's help conventions."""
    return App(cls=Group, no_args_is_help=True, add_completion=False,
               pretty_exceptions_enable=False, **settings)


app = command_app(name="graspbo",
                  help="Find robust grasps of unknown objects with Bayesian optimization.")


class UsageError(Exception):
    """Bad input from the user: reported as one line on stderr with exit code 2."""


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print ``message`` as one line on stderr and return the exit to raise."""
    typer.echo(f"graspbo: error: {message}", err=True)
    return typer.Exit(code)
