"""The dashboard's first page: every run, study and campaign of a store, one row each.

A run's robustness check (the child run ``<run>/robustness``) is no row of its own: its
parent's row carries it, as the lifts of the parent's answer. Each row names the run's
object, robot, mode and strategy (what the list filters by) and its state, which tells a run whose
process is gone (``interrupted``, ``stale``) from one that runs.
"""

from __future__ import annotations

from typing import Any

from graspbo.dashboard.answers import AnswerCache
from graspbo.dashboard.kinds import CAMPAIGN_KIND, campaign_of, check_parent, run_kind
from graspbo.dashboard.views import RunCache
from graspbo.optimize.summary_record import AnswerRecord
from graspbo.robots.catalogue import DEFAULT_ROBOT
from graspbo.store import RunReader, RunRecord

#: The settings of a run's config the list shows and filters by.
SETTINGS = ("object", "robot", "mode", "strategy")


def _check(answer: AnswerRecord | None, check: RunRecord | None) -> dict[str, Any] | None:
    """The row's robustness check: its state and, once it chose, the answer's lifts (in the
    other engine too, ``None`` when it lifted in its own only)."""
    if check is None:
        return None
    chosen = answer if answer is not None and answer["source"] == "robustness_check" else None
    return {"state": check.state.label,
            **{key: None if chosen is None else chosen.get(key)
               for key in ("trial", "lifts", "attempts", "other_engine", "other_lifts",
                           "other_attempts", "test")}}


def _row(store: RunReader, run: RunRecord, check: RunRecord | None, campaign: str | None,
         cache: RunCache, answers: AnswerCache) -> dict[str, Any]:
    best = cache.best(store, run)
    state = run.state
    settings = {key: run.config.get(key) for key in SETTINGS}
    if settings["robot"] is None and run_kind(run) == "optimize":
        settings["robot"] = DEFAULT_ROBOT  # stored before robots were data: the paper's CLASH
    answer = answers.answer(store, run, check) if check is not None else None
    return {
        "name": run.name, "kind": run_kind(run), "status": run.status,
        "state": state.label, "state_text": state.text,
        **{key: value if isinstance(value, str) else None for key, value in settings.items()},
        "n_trials": run.n_trials, "best_y": None if best is None else best[0],
        "best_trial": None if best is None else best[1], "check": _check(answer, check),
        "created": run.created, "finished": run.finished, "campaign": campaign,
    }


def overview(store: RunReader, cache: RunCache, answers: AnswerCache) -> dict[str, Any]:
    """Every run but the robustness checks, with its kind, settings, state, best y and
    check; every campaign with its runs' progress."""
    records = store.list_runs()
    campaigns = [run.name for run in records if run_kind(run) == CAMPAIGN_KIND]
    checks = {parent: run for run in records if (parent := check_parent(run)) is not None}
    runs = [_row(store, run, checks.get(run.name), campaign_of(run.name, campaigns), cache,
                 answers)
            for run in records if check_parent(run) is None]
    summaries = []
    for campaign in campaigns:
        members = [r for r in runs if r["campaign"] == campaign and r["kind"] == "optimize"]
        ys = [r["best_y"] for r in members if r["best_y"] is not None]
        record = next(r for r in runs if r["name"] == campaign)
        summaries.append({
            "name": campaign, "status": record["status"], "state": record["state"],
            "state_text": record["state_text"], "created": record["created"],
            "n_runs": len(members),
            "n_finished": sum(r["status"] == "finished" for r in members),
            "n_trials": sum(r["n_trials"] for r in members),
            "best_y": max(ys) if ys else None,
        })
    return {"store": str(store.path), "runs": runs, "campaigns": summaries}


__all__ = ["SETTINGS", "overview"]
