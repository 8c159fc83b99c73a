"""What the dashboard offers to download: trials as CSV (the store's own export,
:func:`graspbo.store.export.write_csv`) and a run's summary as JSON."""

from __future__ import annotations

import io
from collections import Counter
from typing import Any

from graspbo.dashboard.answers import AnswerCache
from graspbo.dashboard.views import run_summary
from graspbo.outcome import INFEASIBLE_REASONS
from graspbo.store import RunReader
from graspbo.store.export import write_csv


def trials_csv(store: RunReader, names: list[str]) -> str:
    """The trials of the runs ``names`` as CSV, one row a trial, as ``graspbo runs export``
    writes them.

    Raises
    ------
    graspbo.store.RunNotFoundError
        A name the store has no run of.
    """
    selected = [(store.get_run(name), store.trials(name)) for name in dict.fromkeys(names)]
    text = io.StringIO()
    write_csv(selected, text)
    return text.getvalue()


def summary(store: RunReader, name: str, answers: AnswerCache) -> dict[str, Any]:
    """The run ``name`` in one document: its record (with its state), its answer, its trials
    counted by failure (the infeasible poses apart) and the ``summary.json`` that
    ``graspbo optimize`` wrote, when there is one.

    Raises
    ------
    graspbo.store.RunNotFoundError
        The store has no run of that name.
    """
    run = store.get_run(name)
    failures = Counter(t.failure for t in store.trials(name) if t.failure is not None)
    return {
        "run": run.as_dict(),
        "answer": answers.answer(store, run),
        "n_trials": run.n_trials,
        "infeasible": {k: n for k, n in failures.items() if k in INFEASIBLE_REASONS},
        "failed": {k: n for k, n in failures.items() if k not in INFEASIBLE_REASONS},
        "summary_json": run_summary(store.path, name),
    }


__all__ = ["summary", "trials_csv"]
