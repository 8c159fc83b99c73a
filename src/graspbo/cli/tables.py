"""Printing tables whole: a run name, a number or a path is never cut to fit the terminal."""

from __future__ import annotations

from rich.console import Console
from rich.table import Table


def print_table(table: Table, console: Console | None = None) -> None:
    """Print ``table`` at its natural width when that is wider than the console.

    Rich shrinks a table to the console's width by cutting cells (``0.00…``, a run name ending
    in an ellipsis); here the table keeps every cell whole and a narrow terminal wraps the long
    lines instead, so names and values can still be copied.

    Parameters
    ----------
    table : Table
        The table to print.
    console : Console or None
        Where to print (default: a new console on standard output).
    """
    console = console or Console()
    wide = Console(width=100_000, file=console.file, no_color=console.no_color,
                   force_terminal=console.is_terminal, quiet=console.quiet)
    natural = wide.measure(table).maximum
    if natural <= console.width:
        console.print(table)
        return
    Console(width=natural, file=console.file, no_color=console.no_color,
            force_terminal=console.is_terminal, quiet=console.quiet).print(table)
