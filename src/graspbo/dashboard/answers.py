"""A run's answer as the dashboard shows it, kept while neither the run nor its check changed.

The answer is :func:`graspbo.optimize.answer.run_answer`'s, the same as ``graspbo runs best``
and the end of ``graspbo optimize`` give: the robustness check's choice once the check
finished, else the best-y trial, saying so. It depends on the run's trials and on its check's
(the child run ``<run>/robustness``), so it is kept under both trial counts and the check's
status.
"""

from __future__ import annotations

import threading
from typing import Any

from graspbo.dashboard.kinds import check_of
from graspbo.optimize.answer import run_answer
from graspbo.optimize.summary_record import AnswerRecord
from graspbo.store import RunReader, RunRecord

#: Number of runs whose answer is kept (all are forgotten when it is reached).
ANSWER_CACHE_SIZE = 4096


class AnswerCache:
    """Answers of runs (:meth:`graspbo.optimize.answer.RunAnswer.as_dict`). Thread-safe.

    Parameters
    ----------
    size : int
        Number of runs whose answer is kept.
    """

    def __init__(self, size: int = ANSWER_CACHE_SIZE) -> None:
        self.size = size
        self._lock = threading.Lock()
        self._answers: dict[str, tuple[tuple[Any, ...], AnswerRecord]] = {}

    def answer(self, store: RunReader, run: RunRecord,
               check: RunRecord | None = None) -> AnswerRecord | None:
        """The answer of ``run`` as ``store`` holds it now, ``None`` before its first trial.

        Parameters
        ----------
        store : RunReader
            The store of ``run``.
        run : RunRecord
            The run.
        check : RunRecord or None
            Its check's record when the caller has read it (else it is looked up).
        """
        if not run.n_trials:
            return None
        if check is None:
            check = check_of(store, run.name)
        signature = (run.created, run.n_trials, None if check is None
                     else (check.created, check.n_trials, check.status))
        with self._lock:
            kept = self._answers.get(run.name)
            if kept is not None and kept[0] == signature:
                return kept[1]
        answer = run_answer(store, run.name).as_dict()
        with self._lock:
            if len(self._answers) >= self.size:
                self._answers.clear()
            self._answers[run.name] = (signature, answer)
        return answer


__all__ = ["ANSWER_CACHE_SIZE", "AnswerCache"]
