"""Convergence plot of a run: the data (a pure function, tested) and its rendering."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from graspbo.objective import GOOD_GRASP

if TYPE_CHECKING:
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class ConvergenceData:
    """y per trial and the best-so-far curve, trials numbered from 0 (their index), and the
    index of the run's answer (``None``: not marked)."""

    trial: np.ndarray
    y: np.ndarray
    best_so_far: np.ndarray
    n_init: int
    answer: int | None = None


def convergence_data(ys: list[float] | np.ndarray, n_init: int,
                     answer: int | None = None) -> ConvergenceData:
    """The convergence curve of the outcomes ``ys`` in trial order, the trial ``answer``
    marked.

    Raises
    ------
    ValueError
        ``answer`` is not the index of one of ``ys``.
    """
    y = np.asarray(ys, dtype=float).reshape(-1)
    if answer is not None and not 0 <= answer < y.size:
        raise ValueError(f"answer trial #{answer} is not one of the {y.size} trials")
    return ConvergenceData(
        trial=np.arange(y.size),
        y=y,
        best_so_far=np.maximum.accumulate(y) if y.size else y,
        n_init=int(n_init),
        answer=answer,
    )


def convergence_figure(data: ConvergenceData, *, title: str) -> Figure:
    """The figure of ``data``: y per trial, best so far, the initial design shaded and the
    y = 0.5 line, the answer starred; the legend under the axes, where it covers no point."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(6.4, 3.9), dpi=110, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    axes.axvspan(-0.5, data.n_init - 0.5, color="0.92", label="initial design")
    axes.plot(data.trial, data.y, "o", ms=3.5, color="tab:blue", alpha=0.7, label="y per trial")
    axes.step(data.trial, data.best_so_far, where="post", color="tab:red", lw=2,
              label="best so far")
    axes.axhline(GOOD_GRASP, color="0.4", lw=0.8, ls="--",
                 label=f"y = {GOOD_GRASP} (above-average grasp)")
    if data.answer is not None:
        axes.plot([data.answer], [data.y[data.answer]], "*", ms=13, color="tab:green",
                  markeredgecolor="black", label=f"answer (trial #{data.answer})")
    axes.set_xlabel("trial #")
    axes.set_ylabel("y")
    axes.set_title(title, fontsize=10)
    axes.set_xlim(-0.5, max(data.trial[-1] if data.trial.size else 0, 0) + 0.5)
    figure.legend(loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    return figure


def render_convergence(data: ConvergenceData, path: Path, *, title: str) -> Path:
    """Write the :func:`convergence_figure` of ``data`` as a PNG to ``path``."""
    convergence_figure(data, title=title).savefig(path)
    return path
