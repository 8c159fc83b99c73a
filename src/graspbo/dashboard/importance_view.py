"""A run's parameter importance (:mod:`graspbo.dashboard.importance`) as its endpoint returns
it, kept while the run keeps its trial count (fitting the GP takes up to seconds)."""

from __future__ import annotations

import threading

import numpy as np

from graspbo.dashboard.importance import variance_shares
from graspbo.dashboard.views import encode, parameter_names
from graspbo.store import RunReader, RunRecord

#: Number of runs whose importance is kept.
IMPORTANCE_CACHE_SIZE = 8


def importance_view(store: RunReader, run: RunRecord) -> dict[str, object]:
    """The variance share of each parameter of ``run``'s trials; ``problem`` says why there
    is none (fewer than two trials, or trials of different lengths)."""
    trials = store.trials(run.name)
    if len(trials) < 2 or len({len(t.x) for t in trials}) != 1:
        return {"parameters": [], "interactions": None, "n_trials": len(trials),
                "problem": "the importance needs two trials of the same parameters"}
    names = tuple(parameter_names(trials))
    x = np.array([t.x for t in trials])
    shares = variance_shares(x, np.array([t.y for t in trials]), names)
    return {**shares.as_dict(), "problem": None}


class ImportanceCache:
    """Encoded importance views under ``(run, trial count)``. Thread-safe.

    Parameters
    ----------
    size : int
        Number of runs whose view is kept.
    """

    def __init__(self, size: int = IMPORTANCE_CACHE_SIZE) -> None:
        self.size = size
        self._lock = threading.Lock()
        self._views: dict[tuple[str, str, int], str] = {}

    def encoded(self, store: RunReader, run: RunRecord) -> str:
        """The JSON text of :func:`importance_view` of ``run`` as ``store`` holds it now."""
        key = (run.name, run.created, run.n_trials)
        with self._lock:
            if key in self._views:
                return self._views[key]
        text = encode(importance_view(store, run))
        with self._lock:
            self._views[key] = text
            while len(self._views) > self.size:
                del self._views[next(iter(self._views))]
        return text


__all__ = ["IMPORTANCE_CACHE_SIZE", "ImportanceCache", "importance_view"]
