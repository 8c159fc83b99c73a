"""What the dashboard's JSON endpoints return, built from a run store's records.

Trials are immutable and never deleted, so a run's trial count identifies the trials it holds:
the best trial of each run is cached under ``(name, n_trials)`` and a client that already has
``n`` trials of a run gets no trials back while the run still has ``n``.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

from graspbo.objective.pose_space import POSE_PARAMETERS
from graspbo.optimize.plots import convergence_data
from graspbo.optimize.summary import files_dir
from graspbo.store import RunRecord, RunStore, TrialRecord

#: Run config ``kind`` of a campaign; its runs are named ``<campaign>/...``.
CAMPAIGN_KIND = "campaign"

#: The order of the pose-space parameters in x (the stiffness last, when optimized).
PARAMETER_ORDER = (*POSE_PARAMETERS, "stiffness")

#: File name of the picture of a run's best grasp in its summary folder.
BEST_PICTURE = "best_grasp.png"

#: Largest number of runs whose best trial is remembered.
BEST_CACHE_SIZE = 4096

Scalar = float | int | str | bool | None


def run_kind(run: RunRecord) -> str:
    """The ``kind`` of the run's config (``"optimize"``, ``"study"``, ``"campaign"``, ...)."""
    kind = run.config.get("kind")
    return kind if isinstance(kind, str) else "run"


def best_trial(trials: list[TrialRecord]) -> TrialRecord | None:
    """The trial with the highest y, the first of equals (as a finished run reports it)."""
    return max(trials, key=lambda t: (t.y, -t.index)) if trials else None


class BestCache:
    """Best y and trial index of runs, keyed by run name and trial count (thread-safe)."""

    def __init__(self, size: int = BEST_CACHE_SIZE) -> None:
        self.size = size
        self._lock = threading.Lock()
        self._entries: dict[tuple[str, int], tuple[float, int] | None] = {}

    def get(self, store: RunStore, run: RunRecord) -> tuple[float, int] | None:
        """``(best y, its trial index)`` of ``run``, ``None`` for a run without trials."""
        key = (run.name, run.n_trials)
        with self._lock:
            if key in self._entries:
                return self._entries[key]
        best = best_trial(store.trials(run.name)) if run.n_trials else None
        value = None if best is None else (best.y, best.index)
        self.put(key, value)
        return value

    def put(self, key: tuple[str, int], value: tuple[float, int] | None) -> None:
        """Remember ``value`` under ``key`` (forgetting everything when the cache is full)."""
        with self._lock:
            if len(self._entries) >= self.size:
                self._entries.clear()
            self._entries[key] = value


def _campaign_of(name: str, campaigns: list[str]) -> str | None:
    for campaign in campaigns:
        if name.startswith(campaign + "/"):
            return campaign
    return None


def overview(store: RunStore, bests: BestCache) -> dict[str, Any]:
    """Every run with its kind, state and best y; every campaign with its runs' progress."""
    records = store.list_runs()
    campaigns = [run.name for run in records if run_kind(run) == CAMPAIGN_KIND]
    runs = []
    for run in records:
        best = bests.get(store, run)
        runs.append({
            "name": run.name, "kind": run_kind(run), "status": run.status,
            "n_trials": run.n_trials, "best_y": None if best is None else best[0],
            "best_trial": None if best is None else best[1], "created": run.created,
            "finished": run.finished, "campaign": _campaign_of(run.name, campaigns),
        })
    summaries = []
    for campaign in campaigns:
        members = [r for r in runs if r["campaign"] == campaign and r["kind"] == "optimize"]
        ys = [r["best_y"] for r in members if r["best_y"] is not None]
        record = next(r for r in runs if r["name"] == campaign)
        summaries.append({
            "name": campaign, "status": record["status"], "created": record["created"],
            "n_runs": len(members),
            "n_finished": sum(r["status"] == "finished" for r in members),
            "n_trials": sum(r["n_trials"] for r in members),
            "best_y": max(ys) if ys else None,
        })
    return {"store": str(store.path), "runs": runs, "campaigns": summaries}


def _scalar(value: Any) -> Scalar:
    """A table cell: JSON scalars as they are, anything else as its JSON text."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return json.dumps(value, sort_keys=True)


def _parameter_names(trials: list[TrialRecord]) -> list[str]:
    """Names of the x coordinates, from the first trial's pose parameters when they are the
    pose space's (the store keeps their keys sorted, so they are put back in x's order and
    checked against x), else ``x1, x2, ...``."""
    size = max(len(t.x) for t in trials)
    first = trials[0]
    params = (first.pose or {}).get("params")
    if isinstance(params, dict):
        names = [name for name in PARAMETER_ORDER if name in params]
        if len(names) == len(params) == len(first.x) == size and all(
            params[name] == value for name, value in zip(names, first.x, strict=True)
        ):
            return names
    return [f"x{i + 1}" for i in range(size)]


def trial_table(trials: list[TrialRecord]) -> dict[str, Any]:
    """The trials as columns (key, label, group) and rows of scalars, in index order.

    Groups: ``trial`` (index, phase, y, failure), ``parameter`` (x, the optimized parameters),
    ``component`` (every component of the evaluation) and ``seconds`` (the timings).
    """
    if not trials:
        return {"columns": [], "rows": []}
    names = _parameter_names(trials)
    components = list(dict.fromkeys(k for t in trials for k in t.components))
    timings = list(dict.fromkeys(k for t in trials for k in t.timings))
    columns = [
        {"key": "index", "label": "#", "group": "trial"},
        {"key": "phase", "label": "phase", "group": "trial"},
        {"key": "y", "label": "y", "group": "trial"},
        {"key": "failure", "label": "failure", "group": "trial"},
        *({"key": f"x:{n}", "label": n, "group": "parameter"} for n in names),
        *({"key": f"c:{n}", "label": n, "group": "component"} for n in components),
        *({"key": f"t:{n}", "label": n, "group": "seconds"} for n in timings),
    ]
    rows = []
    for t in trials:
        x = list(t.x) + [None] * (len(names) - len(t.x))
        rows.append([
            t.index, t.phase, t.y, t.failure, *x,
            *(_scalar(t.components.get(k)) for k in components),
            *(t.timings.get(k) for k in timings),
        ])
    return {"columns": columns, "rows": rows}


def picture_path(store_path: Path, run: str) -> Path | None:
    """The picture of the best grasp of ``run`` when its summary folder holds one.

    A run name that would lead outside the store's files folder gets ``None``.
    """
    root = files_dir(store_path, "").resolve()
    path = (files_dir(store_path, run) / BEST_PICTURE).resolve()
    if not path.is_relative_to(root) or not path.is_file():
        return None
    return path


def run_view(
    store: RunStore, name: str, bests: BestCache, *, known: int | None = None
) -> dict[str, Any]:
    """The run ``name``: its record and, unless the client ``known`` its trial count already,
    its trial table, convergence curve and best trial.

    Raises
    ------
    graspbo.store.RunNotFoundError
        The store has no run of that name.
    """
    run = store.get_run(name)
    view: dict[str, Any] = {
        "run": {**run.as_dict(), "kind": run_kind(run)},
        "picture": picture_path(store.path, name) is not None,
        "changed": known != run.n_trials,
    }
    if not view["changed"]:
        return view
    trials = store.trials(name)
    best = best_trial(trials)
    bests.put((name, len(trials)), None if best is None else (best.y, best.index))
    n_init = run.config.get("n_init")
    curve = convergence_data([t.y for t in trials], n_init if isinstance(n_init, int) else 0)
    view["run"]["n_trials"] = len(trials)
    view.update({
        "table": trial_table(trials),
        "convergence": {"best_so_far": curve.best_so_far.tolist(), "n_init": curve.n_init},
        "best": None if best is None else {"index": best.index, "y": best.y},
    })
    return view


__all__ = [
    "BEST_PICTURE",
    "CAMPAIGN_KIND",
    "PARAMETER_ORDER",
    "BestCache",
    "best_trial",
    "overview",
    "picture_path",
    "run_kind",
    "run_view",
    "trial_table",
]
