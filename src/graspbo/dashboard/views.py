"""What the dashboard's JSON endpoints return, built from a run store's records.

Trials are immutable and never deleted, so a run's trial count identifies the trials it holds:
what :class:`RunCache` derives from them is kept under ``(name, n_trials)``, and a client that
already has ``n`` trials of a run gets no trials back while the run still has ``n``.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

from graspbo.dashboard.answers import AnswerCache
from graspbo.dashboard.kinds import run_kind, stored_campaign
from graspbo.dashboard.robustness import robustness_view
from graspbo.dashboard.trial_pictures import trial_problem, world_problem
from graspbo.objective.pose_space import POSE_PARAMETERS
from graspbo.optimize.cross_check import CrossCheck
from graspbo.optimize.plots import convergence_data
from graspbo.outcome import INFEASIBLE_REASONS
from graspbo.store import RunReader, RunRecord, TrialRecord, best_trial
from graspbo.store.run_files import files_dir, files_root

#: The order of the pose-space parameters in x (the stiffness last, when optimized).
PARAMETER_ORDER = (*POSE_PARAMETERS, "stiffness")

#: File name of the picture of a run's best grasp in its summary folder.
BEST_PICTURE = "best_grasp.png"

#: File name of a run's summary (best grasp, lift test, robustness check) in that folder.
SUMMARY = "summary.json"

#: Largest number of runs whose best trial is remembered.
BEST_CACHE_SIZE = 4096

#: Number of runs whose trials view is remembered.
VIEW_CACHE_SIZE = 8


def parameter_names(trials: list[TrialRecord]) -> list[str]:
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
    """The trials as columns (key, label, group) and rows of values, in index order.

    Groups: ``trial`` (index, phase, y, failure), ``parameter`` (x, the optimized parameters),
    ``component`` (every component of the evaluation) and ``seconds`` (the timings).
    """
    if not trials:
        return {"columns": [], "rows": []}
    names = parameter_names(trials)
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
    padding = [None] * len(names)
    for t in trials:
        row = [t.index, t.phase, t.y, t.failure, *t.x, *padding[len(t.x):]]
        row += [t.components.get(k) for k in components]
        row += [t.timings.get(k) for k in timings]
        rows.append(row)
    return {"columns": columns, "rows": rows}


def run_file(store_path: Path, run: str, file: str) -> Path | None:
    """The file ``file`` of the summary folder of ``run`` when it holds one.

    A run name that would lead outside the store's files folder gets ``None``.
    """
    root = files_root(store_path).resolve()
    try:
        path = (files_dir(store_path, run) / file).resolve()
    except ValueError:
        return None
    if not path.is_relative_to(root) or not path.is_file():
        return None
    return path


def picture_path(store_path: Path, run: str) -> Path | None:
    """The picture of the best grasp of ``run`` when its summary folder holds one."""
    return run_file(store_path, run, BEST_PICTURE)


def cross_check_text(summary: dict[str, Any] | None) -> str | None:
    """The line of the answer's lift in the other engine, from a run's ``summary.json``
    (:class:`graspbo.optimize.cross_check.CrossCheck`), or ``None`` when it has none."""
    stored = (summary or {}).get("cross_check")
    if not isinstance(stored, dict):
        return None
    try:
        return CrossCheck(**stored).text()
    except TypeError:  # a summary of another version
        return None


def run_summary(store_path: Path, run: str) -> dict[str, Any] | None:
    """The ``summary.json`` that ``graspbo optimize`` wrote for ``run``, when it is readable."""
    path = run_file(store_path, run, SUMMARY)
    if path is None:
        return None
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return summary if isinstance(summary, dict) else None


def encode(payload: Any) -> str:
    """``payload`` as compact strict JSON."""
    return json.dumps(payload, separators=(",", ":"), allow_nan=False)


def trials_view(run: RunRecord, trials: list[TrialRecord]) -> dict[str, Any]:
    """The trial table, best-so-far curve and best trial of ``run``, whose trials are
    ``trials``; the curve as ``[trial index, best y]`` where the best improved, and the last.
    ``infeasible`` names the failures of poses that were never executed
    (:data:`graspbo.outcome.INFEASIBLE_REASONS`), ``no_picture`` the trials that cannot be
    pictured whatever the run (:func:`graspbo.dashboard.trial_pictures.trial_problem`)."""
    best = best_trial(trials) if trials else None
    n_init = run.config.get("n_init")
    curve = convergence_data([t.y for t in trials], n_init if isinstance(n_init, int) else 0)
    values = curve.best_so_far.tolist()
    steps = [[t.index, v] for i, (t, v) in enumerate(zip(trials, values, strict=True))
             if i in (0, len(values) - 1) or v != values[i - 1]]
    return {
        "n_trials": len(trials),
        "table": trial_table(trials),
        "convergence": {"best_so_far": steps, "n_init": curve.n_init},
        "best": None if best is None else {"index": best.index, "y": best.y},
        "infeasible": list(INFEASIBLE_REASONS),
        "no_picture": [t.index for t in trials if trial_problem(t) is not None],
    }


class RunCache:
    """What the dashboard derives from a run's trials, keyed by run name and trial count.

    Reading a run's trials gives both its best trial, kept for every run read (the run list
    shows it), and its encoded :func:`trials_view`, kept for the last runs read (so a run opened
    from the list, or polled, is not read again while its trial count stays). Thread-safe.

    Parameters
    ----------
    size : int
        Number of runs whose trials view is kept.
    best_size : int
        Number of runs whose best trial is kept (all are forgotten when it is reached).
    """

    def __init__(self, size: int = VIEW_CACHE_SIZE, best_size: int = BEST_CACHE_SIZE) -> None:
        self.size = size
        self.best_size = best_size
        self._lock = threading.Lock()
        self._bests: dict[tuple[str, int], tuple[float, int] | None] = {}
        self._views: dict[tuple[str, int], str] = {}

    def _read(self, store: RunReader, run: RunRecord) -> tuple[str, tuple[float, int] | None]:
        trials = store.trials(run.name)
        view = trials_view(run, trials)
        best = None if view["best"] is None else (view["best"]["y"], view["best"]["index"])
        text = encode(view)
        key = (run.name, len(trials))
        with self._lock:
            if len(self._bests) >= self.best_size:
                self._bests.clear()
            self._bests[key] = best
            self._views[key] = text
            while len(self._views) > self.size:
                del self._views[next(iter(self._views))]
        return text, best

    def best(self, store: RunReader, run: RunRecord) -> tuple[float, int] | None:
        """``(best y, its trial index)`` of ``run``, ``None`` for a run without trials."""
        with self._lock:
            if (run.name, run.n_trials) in self._bests:
                return self._bests[(run.name, run.n_trials)]
        return self._read(store, run)[1] if run.n_trials else None

    def encoded(self, store: RunReader, run: RunRecord) -> str:
        """The JSON text of the trials view of ``run`` as ``store`` holds it now."""
        key = (run.name, run.n_trials)
        with self._lock:
            text = self._views.pop(key, None)
            if text is not None:
                self._views[key] = text  # the most recently used last
                return text
        return self._read(store, run)[0]


def run_view(
    store: RunReader, name: str, cache: RunCache, answers: AnswerCache, *,
    known: int | None = None,
) -> str:
    """The run ``name`` as JSON text: its record (with its state), the campaign it belongs to,
    its answer (:meth:`graspbo.optimize.answer.RunAnswer.as_dict`, ``None`` before the first
    trial), whether it has a picture of its best grasp, why its trials cannot be pictured
    (``pictures``, ``None`` when they can), its robustness check once the run finished
    (:func:`graspbo.dashboard.robustness.robustness_view`) and, unless the client ``known``
    its trial count already, its trials view (key ``trials``).

    Raises
    ------
    graspbo.store.RunNotFoundError
        The store has no run of that name.
    """
    run = store.get_run(name)
    summary = run_summary(store.path, name) if run.status == "finished" else None
    head = encode({
        "run": {**run.as_dict(), "kind": run_kind(run)},
        "campaign": stored_campaign(store, name),
        "answer": answers.answer(store, run),
        "cross_check": cross_check_text(summary),
        "picture": picture_path(store.path, name) is not None,
        "pictures": world_problem(run),
        # graspbo optimize checks the answer's robustness after the run finished.
        "robustness": robustness_view(store, name, summary)
        if run.status == "finished" else None,
        "changed": known != run.n_trials,
    })
    if known == run.n_trials:
        return head
    return head[:-1] + ',"trials":' + cache.encoded(store, run) + "}"


__all__ = [
    "BEST_PICTURE",
    "PARAMETER_ORDER",
    "SUMMARY",
    "RunCache",
    "encode",
    "parameter_names",
    "picture_path",
    "run_file",
    "run_summary",
    "run_view",
    "trial_table",
    "trials_view",
]
