"""A campaign as its dashboard page shows it: the paper's table, its claims, its convergence.

The table and claims are the report's (:func:`graspbo.experiments.tables.campaign_table`,
every cell "ours (paper)"; :func:`graspbo.experiments.claims.campaign_claims`), the
convergence bands its
figure's (:func:`graspbo.experiments.plots.convergence_panels`: mean best-so-far over the
repetitions with a 95 % t-interval, per panel and line), clipped to [0, 1] for the chart and
left out below the report's minimum number of runs.
A campaign's view is kept while none of its runs changed.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from graspbo.dashboard.views import encode
from graspbo.experiments.claims import campaign_claims
from graspbo.experiments.plots import MIN_BAND_RUNS, Panel, band_label, convergence_panels
from graspbo.experiments.presets import get_preset
from graspbo.experiments.report import YLABEL
from graspbo.experiments.results import CampaignData, load_campaign
from graspbo.experiments.tables import campaign_table
from graspbo.store import RunNotFoundError, RunReader

#: Number of campaigns whose view is remembered.
CAMPAIGN_CACHE_SIZE = 4


def _panel(panel: Panel) -> dict[str, Any]:
    """One panel's lines as ``[trial, mean, lower, upper]`` rows, clipped to [0, 1], trials
    numbered from 0 as everywhere else in graspbo; a line of fewer than :data:`MIN_BAND_RUNS`
    runs is drawn without its band, as in the report."""
    lines = []
    for label, band in panel.lines:
        columns = [np.clip(values, 0.0, 1.0) for values in (band.mean, band.lower, band.upper)]
        rows = [[trial, *map(float, values)]
                for trial, values in enumerate(zip(*columns, strict=True))]
        lines.append({"label": label, "legend": band_label(label, band), "n_runs": band.n_runs,
                      "band": band.n_runs >= MIN_BAND_RUNS, "points": rows})
    return {"title": panel.title, "n_init": panel.n_init, "lines": lines}


def _machine(data: CampaignData) -> dict[str, Any] | None:
    """The machine of the campaign's last invocation."""
    if not data.sessions:
        return None
    machine = data.sessions[-1].machine
    return {"cpu": machine.get("cpu"), "cores": machine.get("cores"),
            "backends": sorted({s.backend for s in data.sessions}),
            "code": sorted({s.code for s in data.sessions if s.code})}


def campaign_view(store: RunReader, name: str) -> dict[str, Any]:
    """The campaign ``name``: settings, progress, table, claims and convergence panels.

    A campaign of a preset this graspbo does not know gets ``table`` and ``claims`` ``None``
    and the reason in ``problem``.

    Raises
    ------
    graspbo.store.RunNotFoundError
        The store has no campaign of that name.
    """
    try:
        data = load_campaign(store, name)
    except ValueError as error:
        raise RunNotFoundError(str(error)) from None
    record = store.get_run(name)
    finished = [o for o in data.optimizations if o.finished]
    view: dict[str, Any] = {
        "name": name, "status": record.status, "state": record.state.label,
        "state_text": record.state.text, "created": record.created,
        "settings": data.record,
        "runs": len(data.optimizations), "finished": len(finished),
        "trials": sum(len(o.trials) for o in data.optimizations),
        "objects": data.objects(), "sessions": len(data.sessions),
        "wall_time": data.wall_time, "machine": _machine(data),
        "preset": None, "table": None, "claims": None, "convergence": None, "problem": None,
    }
    try:
        preset = get_preset(data.preset)
    except (KeyError, ValueError) as error:
        view["problem"] = str(error)
        return view
    table = campaign_table(data)
    view["preset"] = {"name": preset.name, "table": preset.table,
                      "description": preset.description, "reps": preset.reps,
                      "n_init": preset.n_init, "iterations": preset.iterations}
    view["table"] = {"title": table.title, "header": table.header, "rows": table.rows,
                     "note": table.note}
    view["claims"] = [{"statement": c.statement, "agrees": c.agrees, "evidence": c.evidence}
                      for c in campaign_claims(data)]
    view["convergence"] = {"ylabel": YLABEL[data.preset],
                           "panels": [_panel(p) for p in convergence_panels(data)]}
    return view


class CampaignCache:
    """Encoded campaign views, kept while the campaign's runs keep their trial counts,
    statuses and states (a run whose process is gone turns interrupted or stale). Thread-safe.

    Parameters
    ----------
    size : int
        Number of campaigns whose view is kept.
    """

    def __init__(self, size: int = CAMPAIGN_CACHE_SIZE) -> None:
        self.size = size
        self._lock = threading.Lock()
        self._views: dict[str, tuple[tuple[Any, ...], str]] = {}

    def encoded(self, store: RunReader, name: str) -> str:
        """The JSON text of :func:`campaign_view` of ``name`` as ``store`` holds it now."""
        signature = tuple((r.name, r.n_trials, r.status, r.state.text) for r in store.list_runs()
                          if r.name == name or r.name.startswith(name + "/"))
        with self._lock:
            kept = self._views.get(name)
            if kept is not None and kept[0] == signature:
                return kept[1]
        text = encode(campaign_view(store, name))  # raises when ``name`` is no campaign
        with self._lock:
            self._views.pop(name, None)
            self._views[name] = (signature, text)
            while len(self._views) > self.size:
                del self._views[next(iter(self._views))]
        return text


__all__ = ["CAMPAIGN_CACHE_SIZE", "CampaignCache", "campaign_view"]
