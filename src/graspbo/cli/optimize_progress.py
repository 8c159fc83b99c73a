"""What ``graspbo optimize`` shows while it works: the progress bars, the capability map's
build, and the warnings about a run's trials."""

from __future__ import annotations

import logging
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Column

from graspbo.choices import GATED_STRATEGIES

if TYPE_CHECKING:  # the optimize package is imported when a command runs
    from graspbo.optimize.summary_record import RunSummary


#: Infeasibility reasons that mean the arm cannot bring the hand to the pose at all.
UNREACHABLE = ("outside_capability_map", "no_ik")


def reach_warning(summary: RunSummary) -> str | None:
    """One line when at least half of a gated arm run's trials were poses out of the arm's
    reach, else ``None``. (A gated search spends a trial on an infeasible pose only when it
    finds no feasible one; the paper's search spends them by design.)"""
    infeasible = summary.get("infeasible_trials") or {}
    unreachable = sum(infeasible.get(reason, 0) for reason in UNREACHABLE)
    trials = summary.get("n_trials", 0)
    if (unreachable == 0 or summary.get("mode") != "arm"
            or summary.get("strategy") not in GATED_STRATEGIES or 2 * unreachable < trials):
        return None
    return (f"{unreachable} of {trials} trials were poses the arm cannot reach: "
            "the object may be too far from the arm; move it (--object-pose) or use --mode free")


def replay_warning(resumed: int, replayed: int | None) -> str | None:
    """One line when a resumed run's replay parted from its stored trials, else ``None``."""
    if replayed is None or replayed >= resumed:
        return None
    return (f"stored trial #{replayed} is not what this graspbo proposes there (the run was "
            "made by another version or on another machine): the run continues from its "
            "stored trials, equivalent to, not the same as, an uninterrupted run")


@contextmanager
def announce_builds(console: Console) -> Iterator[None]:
    """Show on stderr (unless ``console`` is quiet) that a capability map is being built."""
    from graspbo.sim.arm.capability_cache import LOG

    if console.quiet:
        yield
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(message)s"))
    level = LOG.level
    LOG.addHandler(handler)
    LOG.setLevel(logging.INFO)
    try:
        yield
    finally:
        LOG.removeHandler(handler)
        LOG.setLevel(level)


def check_caption(attempts: int, candidates: int, worlds: int = 1) -> str:
    """The check's bar's text, short enough that both bars keep every column at 80 columns
    (a longer text makes the table drop the "eta" column): ``"5 lifts x 5 grasps"``, and
    ``"5 x 5 grasps, 2 engines"`` when they are lifted in the other engine too."""
    if worlds > 1:
        return f"{attempts} x {candidates} grasps, {worlds} engines"
    return f"{attempts} lifts x {candidates} grasps"


def progress_bars(console: Console) -> Progress:
    """The trial bar: count, elapsed and remaining time, last y, best y so far (with its
    components); the robustness check's bar below it counts lift attempts.

    Every column but the best-so-far text at the end keeps its width, so on a narrow terminal
    only the components are cut, never the times (``0:00:…``) or the count.
    """
    def fixed(width: int) -> Column:
        return Column(min_width=width, no_wrap=True)

    return Progress(
        TextColumn("[bold]{task.description}", table_column=fixed(10)),
        BarColumn(bar_width=12, table_column=fixed(12)),
        MofNCompleteColumn(table_column=fixed(7)),
        TimeElapsedColumn(table_column=fixed(7)),
        TextColumn("eta", table_column=fixed(3)),
        TimeRemainingColumn(table_column=fixed(7)),
        TextColumn("{task.fields[y]}", table_column=fixed(7)),
        TextColumn("{task.fields[best]}",
                   table_column=Column(no_wrap=True, overflow="ellipsis")),
        console=console, transient=False, disable=console.quiet,
    )


__all__ = ["UNREACHABLE", "announce_builds", "check_caption", "progress_bars", "reach_warning",
           "replay_warning"]
