"""The robustness check of a run as the run page shows it: candidates, lifts, the answer.

:func:`graspbo.optimize.robustness.check_robustness` stores every perturbed lift attempt as a
trial of the child run ``<run>/robustness`` (its config names the candidates in order, the
attempts per candidate and the perturbations), and ``graspbo optimize`` writes the chosen
answer into the run's ``summary.json``. The view joins the two: the attempts from the store
(so a check in progress shows its lifts so far), the answer from the summary once it is written.
"""

from __future__ import annotations

from typing import Any

from graspbo.optimize.robustness import (
    ROBUSTNESS_RUN,
    colliding_links,
    lift_rate_interval,
    stored_reach,
)
from graspbo.store import RunNotFoundError, RunReader, TrialRecord


def _attempt(trial: TrialRecord) -> dict[str, Any]:
    components = trial.components
    return {"attempt": components.get("attempt"), "success": trial.y > 0.0,
            "reason": trial.failure, "rise": components.get("rise"),
            "slip": components.get("slip")}


def _answer(summary: dict[str, Any] | None) -> tuple[int | None, str | None]:
    """The answer's trial index and the check's one-line summary, from ``summary.json``."""
    stored = (summary or {}).get("robustness")
    if not isinstance(stored, dict):
        return None, None
    answer = stored.get("answer")
    trial = answer.get("trial") if isinstance(answer, dict) else None
    line = stored.get("summary")
    return (trial if isinstance(trial, int) else None,
            line if isinstance(line, str) else None)


def _lifts(tried: list[dict[str, Any]]) -> dict[str, Any]:
    lifts = sum(a["success"] for a in tried)
    return {"lifts": lifts, "tried": len(tried),
            "rate_interval": list(lift_rate_interval(lifts, len(tried))) if tried else None,
            "attempts": sorted(tried, key=lambda a: a["attempt"] or 0)}


def _candidate(index: int, tried: list[dict[str, Any]], other: list[dict[str, Any]] | None,
               links: int, reached: int | None) -> dict[str, Any]:
    return {"trial": index, **_lifts(tried), "other": None if other is None else _lifts(other),
            "colliding_links": links, "reached": reached}


def robustness_view(store: RunReader, run: str,
                    summary: dict[str, Any] | None) -> dict[str, Any] | None:
    """The robustness check of ``run``, or ``None`` when it has none.

    Parameters
    ----------
    store : RunReader
        The store holding ``run`` and its child run ``<run>/robustness``.
    run : str
        The optimization run.
    summary : dict or None
        The run's ``summary.json``, when its files folder holds one.

    Returns
    -------
    dict or None
        ``status`` of the check, ``perturbation`` (the magnitudes, as the check describes
        them), ``attempts`` per candidate, ``candidates`` in the check's order (each with its
        ``trial`` index, ``lifts``, ``tried``, the 95 % ``rate_interval`` of its lift rate
        (Clopper-Pearson, ``None`` before its first attempt), every attempt's ``success``,
        ``reason``, ``rise`` and ``slip``, and ``other``: the same of its lifts in the other
        engine, ``None`` when the check lifts in its own only, ``colliding_links``, the
        hand links its pose starts with in the object, and ``reached``, at how many of the
        check's ``reach_draws`` further placements its feasibility check accepts it, ``None``
        when not counted), the ``other_engine`` and
        ``other_world`` the check lifts in too (``None``: none), the ``answer`` trial and the
        check's ``summary`` line (both ``None`` until ``summary.json`` holds them).
    """
    try:
        child = store.get_run(f"{run}/{ROBUSTNESS_RUN}")
    except RunNotFoundError:
        return None
    config = child.config
    order = [int(index) for index in config.get("candidates") or []]
    attempts: dict[int, list[dict[str, Any]]] = {index: [] for index in order}
    elsewhere: dict[int, list[dict[str, Any]]] = {}
    for trial in store.trials(child.name):
        index = int(trial.components.get("trial", -1))
        attempts.setdefault(index, [])
        where = attempts if trial.components.get("engine") is None else elsewhere
        where.setdefault(index, []).append(_attempt(trial))
    other = config.get("other_engine")
    answer, line = _answer(summary)
    starts = {t.index: colliding_links(t.components) for t in store.trials(run)
              if t.index in attempts}
    reach, draws = stored_reach(config)
    return {
        "status": child.status,
        "perturbation": config.get("perturbation"),
        "attempts": config.get("attempts"),
        "reach_draws": draws or None,
        "other_engine": other,
        "other_world": config.get("other_world"),
        "candidates": [_candidate(index, tried, None if other is None
                                  else elsewhere.get(index, []), starts.get(index, 0),
                                  reach.get(index))
                       for index, tried in attempts.items()],
        "answer": answer,
        "summary": line,
    }


__all__ = ["robustness_view"]
