"""Report figures: convergence bands (data computed purely, then drawn) and grasp galleries."""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from graspbo.experiments.presets import METRIC_LABELS
from graspbo.experiments.results import Band, CampaignData, Optimization, best_so_far_band
from graspbo.experiments.tables import object_name
from graspbo.objective import GOOD_GRASP
from graspbo.optimize.picture import trial_facts

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Which trial value each preset's convergence figure follows.
COMPONENT = {"ablation": "y_simple", "objects": "y", "metrics": "y", "transfer": "y",
             "real": "y"}
#: Fewest runs whose 95 % band is drawn: with two, the t-interval spans about 25 standard
#: errors (t = 12.7), which says nothing about a score in [0, 1].
MIN_BAND_RUNS = 3
#: Inches of a convergence panel: its least width, and its height without the legend under it.
PANEL_WIDTH, PANEL_HEIGHT = 4.2, 3.6
#: Inches a panel is wider than its legend (the y axis' labels of the first).
LEGEND_MARGIN = 0.8


@dataclass(frozen=True)
class Panel:
    """One axes of a convergence figure: a title and a band per line."""

    title: str
    lines: list[tuple[str, Band]]
    n_init: int


def _line_label(optimization: Optimization, preset: str) -> str:
    suffix = ", robust" if optimization.robust else ""
    if preset in ("metrics", "transfer"):
        metric = optimization.metric
        return (METRIC_LABELS[metric] if metric else optimization.label) + suffix
    if preset in ("objects", "real"):
        return object_name(optimization.object) + suffix
    return optimization.label + suffix


def convergence_panels(data: CampaignData) -> list[Panel]:
    """Best-so-far bands of the campaign's cells, grouped into panels as the paper plots them.

    Ablation: one panel per object, a line per evaluation function (y_simple, the common
    metric). Objects and real: one panel, a line per object. Metrics and transfer: one panel
    per object, a line per metric.
    """
    component = COMPONENT[data.preset]
    panels: dict[str, dict[str, list[np.ndarray]]] = {}
    n_init = 0
    for optimizations in data.cells().values():
        first = optimizations[0]
        n_init = max(n_init, first.n_init)
        if data.preset in ("objects", "real"):
            title = "y_gr" if data.preset == "objects" else "y_gr in the perturbed world"
        else:
            title = object_name(first.object)
        curves = panels.setdefault(title, {})
        curves.setdefault(_line_label(first, data.preset), []).extend(
            o.values(component) for o in optimizations)
    return [Panel(title, [(label, best_so_far_band(c)) for label, c in lines.items()], n_init)
            for title, lines in panels.items()]


def band_label(label: str, band: Band) -> str:
    """The legend entry of a line: its label, its number of runs, and whether it has a band."""
    if band.n_runs < MIN_BAND_RUNS:
        return f"{label} (n={band.n_runs}, too few runs for a band)"
    return f"{label} (n={band.n_runs})"


def trial_range(panel: Panel) -> tuple[float, float]:
    """The trial axis of ``panel``: every trial number (from 0) with half a trial either side,
    as the run's own convergence plot (:mod:`graspbo.optimize.plots`) shows it."""
    last = max((int(band.trial[-1]) for _label, band in panel.lines if band.trial.size),
               default=0)
    return -0.5, last + 0.5


def convergence_figure(panels: list[Panel], *, ylabel: str, title: str) -> Figure:
    """``panels`` side by side: mean best-so-far with its 95 % band (drawn for
    :data:`MIN_BAND_RUNS` runs or more), the initial design shaded, the y = 0.5 line, integer
    trial numbers from 0 on the x axis; each panel's legend under it, one entry a row, where it
    covers no line. The figure is made as wide and as tall as the legends need, so none is
    cut, however few panels or long labels there are."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    figure = Figure(figsize=(PANEL_WIDTH * len(panels), PANEL_HEIGHT), dpi=110,
                    layout="constrained")
    canvas = FigureCanvasAgg(figure)
    axes = figure.subplots(1, len(panels), squeeze=False, sharey=True)[0]
    legends = []
    for ax, panel in zip(axes, panels, strict=True):
        ax.axvspan(-0.5, panel.n_init - 0.5, color="0.93", label="initial design")
        for label, band in panel.lines:
            (line,) = ax.plot(band.trial, band.mean, lw=1.8, label=band_label(label, band))
            if band.n_runs >= MIN_BAND_RUNS:
                ax.fill_between(band.trial, band.lower, band.upper, color=line.get_color(),
                                alpha=0.2, lw=0)
        ax.axhline(GOOD_GRASP, color="0.4", lw=0.8, ls="--", label=f"y = {GOOD_GRASP}")
        ax.set_title(panel.title, fontsize=10)
        ax.set_xlabel("trial #")
        ax.set_xlim(*trial_range(panel))
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        legends.append(ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16),
                                 ncols=1, frameon=False))
    axes[0].set_ylabel(ylabel)
    figure.suptitle(title, fontsize=11)
    # a legend's size does not depend on the figure's: measure them, then make room
    renderer = canvas.get_renderer()
    extents = [legend.get_window_extent(renderer) for legend in legends]
    width = max(PANEL_WIDTH, max(e.width for e in extents) / figure.dpi + LEGEND_MARGIN)
    height = PANEL_HEIGHT + max(e.height for e in extents) / figure.dpi
    figure.set_size_inches(width * len(panels), height)
    return figure


def render_convergence(panels: list[Panel], path: Path, *, ylabel: str, title: str) -> Path:
    """Write the :func:`convergence_figure` of ``panels`` as a PNG to ``path``."""
    convergence_figure(panels, ylabel=ylabel, title=title).savefig(path)
    return path


def best_per_cell(data: CampaignData) -> list[Optimization]:
    """The best-scoring optimization of every cell, in campaign order."""
    return [max(optimizations, key=lambda o: (o.best.y, -o.rep))
            for optimizations in data.cells().values()]


def gallery_title(optimization: Optimization) -> str:
    """The title of a cell's best grasp: object and cell label, run, seed, trial and facts."""
    best = optimization.best
    return (f"{object_name(optimization.object)}: {optimization.label}\n"
            f"run r{optimization.rep:02d} (seed {optimization.seed}), trial #{best.index}\n"
            f"{trial_facts(best)}")


def gallery_grid(count: int) -> tuple[int, int]:
    """Rows and columns of a gallery of ``count`` pictures: the squarest grid that holds them
    (columns first), so no row but the last has an empty slot."""
    if count < 1:
        raise ValueError(f"a gallery needs at least one picture, got {count}")
    columns = math.ceil(math.sqrt(count))
    return math.ceil(count / columns), columns


def gallery_figure(pictures: list[tuple[str, bytes]]) -> Figure:
    """The ``(title, png)`` pictures in a :func:`gallery_grid`, each under its title."""
    from matplotlib import image as mpimg
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    images = [(title, mpimg.imread(io.BytesIO(png), format="png")) for title, png in pictures]
    rows, columns = gallery_grid(len(images))
    height, width = images[0][1].shape[:2]
    panel = 3.6
    figure = Figure(figsize=(panel * columns, rows * (panel * height / width + 0.55)), dpi=110,
                    layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, columns, squeeze=False)
    for ax in axes.flat:
        ax.set_axis_off()
    for ax, (title, picture) in zip(axes.flat, images, strict=False):
        ax.imshow(picture)
        ax.set_title(title, fontsize=7)
    return figure


def render_gallery(data: CampaignData, path: Path, *, width: int = 320,
                   height: int = 240) -> Path | None:
    """Render the best grasp of every cell from the simulator into one PNG grid.

    Returns ``None`` when no optimization has a stored pose.
    """
    from graspbo.executor import Renders
    from graspbo.experiments.worlds import process_worlds, world_from_record
    from graspbo.objective.frames import pose_from_dict

    pictures = []
    for optimization in best_per_cell(data.part(robust=False)):
        pose = optimization.best.pose
        if pose is None:
            continue
        spec = world_from_record(optimization.world_spec, optimization.seed)
        executor = process_worlds().executor(spec)
        if not isinstance(executor, Renders):
            continue  # a world that cannot picture its grasps
        pictures.append((gallery_title(optimization),
                         executor.render(pose_from_dict(pose), width=width, height=height)))
    if not pictures:
        return None
    gallery_figure(pictures).savefig(path)
    return path
