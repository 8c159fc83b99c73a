"""``graspbo capability-map build|show``: the arm's reachability map over the workbench."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import typer

from graspbo.cli.app import app, command_app, fail

if TYPE_CHECKING:  # the simulator is imported when the command runs
    from graspbo.sim.arm.capability_map import CapabilityMap

capability_app = command_app(
    help="Build or show the arm's capability (reachability) map over the workbench.",
)
app.add_typer(capability_app, name="capability-map")

_VOXEL = typer.Option(0.05, "--voxel", help="Voxel edge, metres.")
_DIRECTIONS = typer.Option(32, "--directions", help="Approach directions per voxel.")
_ROLLS = typer.Option(8, "--rolls", help="Palm rolls per direction.")
_SAMPLES = typer.Option(4_000_000, "--samples", help="Joint vectors sampled (FK construction).")
_SEED = typer.Option(0, "--seed", help="Seed of the joint samples.")
_CACHE = typer.Option(None, "--cache-dir", help="Cache root (default $GRASPBO_CACHE_DIR, "
                                                "else ~/.cache/graspbo).")


def _inputs(voxel: float, directions: int, rolls: int, samples: int, seed: int) -> tuple:
    from graspbo.sim.arm.capability_map import CapabilityMapError, CapabilitySpec
    from graspbo.sim.arm.robot import ArmSpec
    from graspbo.sim.hand.spec import HandSpec
    from graspbo.sim.world import TableSpec

    try:
        spec = CapabilitySpec(voxel_size=voxel, n_directions=directions, n_rolls=rolls,
                              n_samples=samples, seed=seed)
    except CapabilityMapError as error:
        raise fail(str(error)) from error
    return ArmSpec(), TableSpec(), HandSpec().palm_size[2], spec


def _summary(capability_map: CapabilityMap, path: Path) -> dict[str, object]:
    index = capability_map.voxel_index
    return {
        "key": capability_map.key,
        "path": str(path),
        "voxels": list(capability_map.shape),
        "directions": capability_map.n_directions,
        "rolls": capability_map.n_rolls,
        "reachable_voxels": int((index > 0).sum()),
        "mean_index": round(float(index.mean()), 4),
        "build_seconds": round(capability_map.build_seconds, 2),
    }


def _print(summary: dict[str, object], output_format: str) -> None:
    if output_format == "json":
        typer.echo(json.dumps(summary))
        return
    width = max(len(name) for name in summary)
    for name, value in summary.items():
        typer.echo(f"{name.ljust(width)}  {value}")


@capability_app.command("build")
def build(
    voxel: float = _VOXEL, directions: int = _DIRECTIONS, rolls: int = _ROLLS,
    samples: int = _SAMPLES, seed: int = _SEED, cache_dir: Path | None = _CACHE,
    rebuild: bool = typer.Option(False, "--rebuild", help="Build even if a map is cached."),
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
    quiet: bool = typer.Option(False, "-q", "--quiet", help="No progress bar."),
) -> None:
    """Build the map by forward-kinematics sampling and save it in the cache."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from graspbo.sim.arm.capability_cache import capability_map_for, map_path

    arm, table, palm, spec = _inputs(voxel, directions, rolls, samples, seed)
    progress = Progress(TextColumn("capability map"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("samples"), TimeElapsedColumn(), TimeRemainingColumn(),
                        console=Console(stderr=True), disable=quiet or output_format == "json")
    with progress:
        task = progress.add_task("build", total=spec.n_samples)
        built = capability_map_for(
            arm, table, palm, spec, directory=cache_dir, rebuild=rebuild,
            progress=lambda done, total: progress.update(task, completed=done),
        )
    _print(_summary(built, map_path(built.key, cache_dir)), output_format)


@capability_app.command("show")
def show(
    output: Path = typer.Option(Path("capability_map.png"), "--out", "-o",
                                help="PNG file to write."),
    heights: str = typer.Option("0.05,0.15,0.3,0.45", "--heights",
                                help="Comma-separated slice heights above the table top, m."),
    voxel: float = _VOXEL, directions: int = _DIRECTIONS, rolls: int = _ROLLS,
    samples: int = _SAMPLES, seed: int = _SEED, cache_dir: Path | None = _CACHE,
) -> None:
    """Write a PNG of horizontal slices of the cached map's reachability index."""
    from graspbo.sim.arm.capability_cache import cached_map_path, load_map
    from graspbo.sim.arm.capability_map import CapabilityMapError
    from graspbo.sim.arm.capability_plot import index_slices, render_slices

    arm, table, palm, spec = _inputs(voxel, directions, rolls, samples, seed)
    try:
        levels = [table.top_height + float(h) for h in heights.split(",") if h.strip()]
    except ValueError as error:
        raise fail(f"--heights must be comma-separated numbers, got {heights!r}") from error
    if not levels:
        raise fail("--heights must name at least one height")
    path = cached_map_path(arm, table, palm, spec, cache_dir)
    if not path.exists():
        raise fail(f"no map cached for these parameters at {path}; run "
                   "'graspbo capability-map build' with the same options first")
    try:
        slices = index_slices(load_map(path), levels)
    except CapabilityMapError as error:
        raise fail(str(error)) from error
    render_slices(slices, arm.base_transform(table)[:3, 3], output)
    typer.echo(str(output))
