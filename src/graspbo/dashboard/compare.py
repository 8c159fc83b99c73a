"""Several runs on one convergence chart: each run's best-so-far, and the mean of a group of
runs with its 95 % band.

Runs are grouped by a setting of their config (``object``, ``mode``, ``strategy``), by all
three (``settings``), or by campaign cell (``cell``: the name without its last part, so
``camp/mug/eps/r00`` and ``camp/mug/eps/r01`` are one cell); ``run`` groups nothing. A group's
band is the report's (:func:`graspbo.experiments.results.best_so_far_band`: a t-interval over
the group's runs, trial by trial, cut to the shortest run), drawn from
:data:`graspbo.experiments.plots.MIN_BAND_RUNS` runs on.
"""

from __future__ import annotations

import math
from typing import Any, Literal, get_args

import numpy as np

from graspbo.experiments.plots import MIN_BAND_RUNS
from graspbo.experiments.results import SCORE_RANGE, best_so_far_band
from graspbo.store import RunReader, RunRecord

#: What runs can be grouped by.
Grouping = Literal["run", "cell", "object", "mode", "strategy", "settings"]
GROUPINGS: tuple[str, ...] = get_args(Grouping)

#: Settings of a run's config that name its group.
SETTINGS = ("object", "mode", "strategy")


def group_of(run: RunRecord, grouping: str) -> str:
    """The label of the group of ``run`` under ``grouping`` (one of :data:`GROUPINGS`).

    Raises
    ------
    ValueError
        An unknown ``grouping``.
    """
    if grouping == "run":
        return run.name
    if grouping == "cell":
        return run.name.rpartition("/")[0] or run.name
    if grouping == "settings":
        return " · ".join(str(run.config.get(key) or "?") for key in SETTINGS)
    if grouping in SETTINGS:
        return str(run.config.get(grouping) or "?")
    raise ValueError(f"group by one of {', '.join(GROUPINGS)}, not {grouping!r}")


def _group(label: str, curves: list[np.ndarray]) -> dict[str, Any]:
    """The mean best-so-far of ``curves`` with its band, as ``[trial, mean, lower, upper]``."""
    inside = all(SCORE_RANGE[0] <= c.min() and c.max() <= SCORE_RANGE[1] for c in curves)
    band = best_so_far_band(curves, bounds=SCORE_RANGE if inside else (-math.inf, math.inf))
    points = [[trial, *map(float, values)]
              for trial, values in enumerate(zip(band.mean, band.lower, band.upper,
                                                 strict=True))]
    return {"label": label, "n_runs": band.n_runs, "band": band.n_runs >= MIN_BAND_RUNS,
            "points": points}


def compare_view(store: RunReader, names: list[str], grouping: str = "run") -> dict[str, Any]:
    """The runs ``names`` side by side: each one's best-so-far (trials from 0) and settings,
    and, when ``grouping`` puts several runs together, each group's mean and band.

    Raises
    ------
    graspbo.store.RunNotFoundError
        A name the store has no run of.
    ValueError
        An unknown ``grouping``.
    """
    runs: list[dict[str, Any]] = []
    curves: dict[str, list[np.ndarray]] = {}
    for name in dict.fromkeys(names):
        run = store.get_run(name)
        label = group_of(run, grouping)
        ys = np.array([t.y for t in store.trials(name)], dtype=float)
        best = np.maximum.accumulate(ys) if ys.size else ys
        runs.append({"name": name, "group": label, "best_so_far": best.tolist(),
                     **{key: run.config.get(key) for key in SETTINGS}})
        if ys.size:
            curves.setdefault(label, []).append(best)
    groups = [_group(label, members) for label, members in curves.items()
              if grouping != "run"]
    return {"grouping": grouping, "groupings": list(GROUPINGS), "runs": runs, "groups": groups}


__all__ = ["GROUPINGS", "Grouping", "compare_view", "group_of"]
