"""Report figures: convergence bands (data computed purely, then drawn) and grasp galleries."""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.experiments.presets import METRIC_LABELS
from graspbo.experiments.results import Band, CampaignData, Optimization, best_so_far_band
from graspbo.experiments.tables import object_name

#: Which trial value each preset's convergence figure follows.
COMPONENT = {"ablation": "y_simple", "objects": "y", "metrics": "y", "transfer": "y",
             "real": "y"}


@dataclass(frozen=True)
class Panel:
    """One axes of a convergence figure: a title and a band per line."""

    title: str
    lines: list[tuple[str, Band]]
    n_init: int


def _line_label(optimization: Optimization, preset: str) -> str:
    if preset in ("metrics", "transfer"):
        metric = optimization.metric
        return METRIC_LABELS[metric] if metric else optimization.label
    if preset in ("objects", "real"):
        return object_name(optimization.object)
    return optimization.label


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


def render_convergence(panels: list[Panel], path: Path, *, ylabel: str, title: str) -> Path:
    """Draw ``panels`` side by side: mean best-so-far with its 95 % band; write a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    figure, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.4), dpi=110,
                                squeeze=False, sharey=True)
    for ax, panel in zip(axes[0], panels, strict=True):
        ax.axvspan(0.5, panel.n_init + 0.5, color="0.93")
        for label, band in panel.lines:
            (line,) = ax.plot(band.trial, band.mean, lw=1.8, label=f"{label} (n={band.n_runs})")
            ax.fill_between(band.trial, band.lower, band.upper, color=line.get_color(),
                            alpha=0.2, lw=0)
        ax.axhline(0.5, color="0.4", lw=0.8, ls="--")
        ax.set_title(panel.title, fontsize=10)
        ax.set_xlabel("trial")
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel(ylabel)
    figure.suptitle(title, fontsize=11)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return path


def best_per_cell(data: CampaignData) -> list[tuple[str, str, Optimization]]:
    """``(row, column, optimization)``: the best-scoring optimization of every cell."""
    chosen = []
    for optimizations in data.cells().values():
        best = max(optimizations, key=lambda o: (o.best.y, -o.rep))
        chosen.append((object_name(best.object), _line_label(best, data.preset), best))
    return chosen


def render_gallery(data: CampaignData, path: Path, *, width: int = 320,
                   height: int = 240) -> Path | None:
    """Render the best grasp of every cell from the simulator into one PNG grid.

    Returns ``None`` when no optimization has a stored pose.
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import image as mpimg
    from matplotlib import pyplot as plt

    from graspbo.experiments.worlds import WorldSpec, process_worlds
    from graspbo.objective.frames import pose_from_dict

    entries = [(r, c, o, o.best.pose) for r, c, o in best_per_cell(data)
               if o.best.pose is not None]
    if not entries:
        return None
    rows = list(dict.fromkeys(r for r, _c, _o, _p in entries))
    columns = list(dict.fromkeys(c for _r, c, _o, _p in entries))
    figure, axes = plt.subplots(len(rows), len(columns), squeeze=False, dpi=110,
                                figsize=(3.4 * len(columns), 1.7 * len(rows) + 0.3))
    for ax in axes.flat:
        ax.axis("off")
    for row, column, optimization, pose in entries:
        spec = WorldSpec(**optimization.world_spec)
        executor = process_worlds().executor(spec, seed=optimization.seed)
        png = executor.render(pose_from_dict(pose), width=width,
                              height=height)
        ax = axes[rows.index(row)][columns.index(column)]
        ax.imshow(mpimg.imread(io.BytesIO(png), format="png"))
        ax.set_title(f"{row}, {column}\ny = {optimization.best.y:.3f} "
                     f"(run r{optimization.rep:02d})", fontsize=7)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
    return path
