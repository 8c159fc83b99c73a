"""The studies of a run store: their registry, the service's resources and its reads.

A study is a run of the :class:`graspbo.store.RunStore` whose config has ``kind = "study"``; its
told trials are the run's trials and the trials handed out and not yet told are the run's
pending trials (:meth:`graspbo.store.RunReader.pending`). :class:`StudyRegistry` creates studies
(and stores a larger budget), lists them and reads their status, best trial, trials and
exports; :class:`graspbo.service.studies.StudyService` adds ask and tell.

Threads: each thread gets its own store connection, and the calls on one study are serialized
by a per-study lock.
"""

from __future__ import annotations

import io
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from graspbo.optimize.answer import run_answer
from graspbo.optimize.config import settings_differences
from graspbo.optimize.robustness import lift_rate_interval
from graspbo.optimize.summary_record import AnswerRecord
from graspbo.service.config import STUDY_KIND, StudyConfig
from graspbo.service.errors import StudyConflictError, StudyNotFoundError
from graspbo.service.study_state import StudyState
from graspbo.store import RunExistsError, RunNotFoundError, RunReader, RunStore, best_trial


class StudyRegistry:
    """The studies of one store file: create them and read them (ask and tell are
    :class:`graspbo.service.studies.StudyService`'s).

    Parameters
    ----------
    store_path : str or Path
        The run store (created when missing).
    clock : callable
        Unix time source, default :func:`time.time` (replaceable in tests).
    """

    def __init__(self, store_path: str | Path, *, clock: Callable[[], float] = time.time):
        self.store_path = Path(store_path)
        self.clock = clock
        self._local = threading.local()
        self._guard = threading.Lock()
        self._locks: dict[str, threading.Lock] = {}
        self._studies: dict[str, tuple[dict[str, Any], StudyState]] = {}  # by config
        self._store()  # fail now, not at the first request, on an unusable store

    # -- resources ---------------------------------------------------------------------------

    def _store(self) -> RunStore:
        """This thread's connection to the store."""
        local = self._local
        if getattr(local, "store", None) is None:
            local.store = RunStore(self.store_path)
        return local.store

    def _lock(self, name: str) -> threading.Lock:
        with self._guard:
            return self._locks.setdefault(name, threading.Lock())

    def _study(self, store: RunStore, name: str) -> StudyState:
        """The study ``name`` in memory, rebuilt when its stored config changed (a new budget,
        stored by this service or another process sharing the store)."""
        try:
            run = store.get_run(name)
        except RunNotFoundError:
            raise StudyNotFoundError(f"no study named {name!r}") from None
        if run.config.get("kind") != STUDY_KIND:
            raise StudyNotFoundError(
                f"run {name!r} is not a study (it was written by graspbo optimize)"
            )
        cached = self._studies.get(name)
        if cached is not None and cached[0] == run.config:
            return cached[1]
        config = StudyConfig.from_dict(run.config)
        study = StudyState(config, config.pose_space())
        self._studies[name] = (run.config, study)
        return study

    # -- studies -----------------------------------------------------------------------------

    def create(self, name: str, config: StudyConfig, *,
               extend_budget: bool = False) -> tuple[dict[str, Any], bool]:
        """Create the study ``name``; an existing one with the same config is returned as is.

        An existing study given another budget (``iterations``) is refused unless
        ``extend_budget``: then the new budget is stored (a finished study runs again when it
        allows more trials) and the study continues to it; a budget below the trials told or
        pending is refused even then.

        Returns
        -------
        status : dict
            :meth:`status` of the study.
        created : bool
            Whether this call created it.

        Raises
        ------
        StudyConflictError
            A run of that name exists with another config (or is not a study), or with another
            budget and ``extend_budget`` is false or the budget is too small.
        """
        store = self._store()
        payload = {"kind": STUDY_KIND, **config.to_dict()}
        with self._lock(name):
            try:
                store.create_run(name, payload, config.seed)
                created = True
            except RunExistsError:
                existing = store.get_run(name).config
                if existing.get("kind") != STUDY_KIND:
                    raise StudyConflictError(
                        f"run {name!r} exists and is not a study; choose another name"
                    ) from None
                stored = StudyConfig.from_dict(existing)
                if stored != config:
                    told = self._change_budget(store, name, stored, config, extend_budget)
                    store.update_run_config(name, payload, reopen=told < config.n_trials)
                    if told >= config.n_trials:
                        store.finish_run(name)
                created = False
        return self.status(name), created

    @staticmethod
    def _change_budget(store: RunReader, name: str, stored: StudyConfig, given: StudyConfig,
                       extend_budget: bool) -> int:
        """Check that the study ``name``, stored with ``stored``, may take the budget of
        ``given``, which differs from it (see :meth:`create`); the number of its told trials."""
        differences = settings_differences(stored.to_dict(), given.to_dict())
        if replace(stored, iterations=given.iterations) != given:
            raise StudyConflictError(
                f"study {name!r} exists with other settings: {differences}; choose another "
                "name or create it with the same settings"
            )
        if not extend_budget:
            raise StudyConflictError(
                f"study {name!r} exists with another budget: {differences}; create it with "
                f"extend_budget: true to store the new budget ({given.n_trials} trials), or "
                f"with iterations {stored.iterations} to continue it"
            )
        told, pending = len(store.trials(name)), len(store.pending(name))
        if given.n_trials < told + pending:
            out = f" and {pending} pending" if pending else ""
            raise StudyConflictError(
                f"study {name!r} has {told} trials told{out}; a budget of {given.n_trials} "
                f"trials (iterations {given.iterations}) is smaller, even with extend_budget"
            )
        return told

    def names(self) -> list[str]:
        """Names of the store's studies, in creation order."""
        store = self._store()
        return [run.name for run in store.list_runs() if run.config.get("kind") == STUDY_KIND]

    def status(self, name: str) -> dict[str, Any]:
        """State of the study, led by its answer (:func:`_answer`; ``None`` before a trial is
        told): progress, pending trials, best trial and settings."""
        store = self._store()
        with self._lock(name):
            study = self._study(store, name)
            trials = store.trials(name)
            pending = store.pending(name)
            run = store.get_run(name)
            answer = _answer(store, name, study.pose_space.space.names) if trials else None
        now = self.clock()
        config = study.config
        best = best_trial(trials) if trials else None
        return {
            "answer": answer,
            "name": name,
            "status": run.status,
            "n_told": len(trials),
            "n_trials": config.n_trials,
            "complete": len(trials) >= config.n_trials,
            "pending": [{
                "trial": row.index, "phase": row.phase, "attempts": row.attempts,
                "issued_at": row.issued,
                "reissue_in": max(0.0, row.issued + config.pending_timeout - now),
            } for row in pending],
            "best": None if best is None else study.trial_view(best),
            "config": config.to_dict(),
        }

    def best(self, name: str) -> dict[str, Any]:
        """The best told trial of the study (highest y, earliest of equals)."""
        store = self._store()
        with self._lock(name):
            study = self._study(store, name)
            trials = store.trials(name)
        if not trials:
            raise StudyNotFoundError(f"study {name!r} has no told trial yet")
        return study.trial_view(best_trial(trials))

    def trials(self, name: str) -> list[dict[str, Any]]:
        """Every told trial of the study, in index order."""
        store = self._store()
        with self._lock(name):
            study = self._study(store, name)
            return [study.trial_view(t) for t in store.trials(name)]

    def export(self, name: str, fmt: str) -> str:
        """The study's run and trials as ``"json"`` or ``"csv"`` text (the store's export)."""
        store = self._store()
        with self._lock(name):
            self._study(store, name)
            buffer = io.StringIO()
            if fmt == "csv":
                store.export_csv(buffer, [name])
            else:
                store.export_json(buffer, [name])
        return buffer.getvalue()


def _answer(store: RunStore, name: str, names: tuple[str, ...]) -> AnswerRecord:
    """The answer of the study ``name``, which has a told trial, as
    :meth:`graspbo.optimize.answer.RunAnswer.as_dict` (the shape every graspbo answer has),
    its parameters in the order of the study's space, whose parameter ``names`` these are.

    A study has no robustness check: its answer is its best-y trial (``source`` is
    ``"best_y"``), and when the robot told a lift test of that trial, its ``lifts`` of
    ``attempts`` (1 or 0 of 1) and their ``lift_rate_interval`` are that test's.
    """
    answer = run_answer(store, name)
    view = answer.as_dict()
    params = view["pose"]["params"]
    view["pose"]["params"] = {**{key: params[key] for key in names if key in params}, **params}
    lift = answer.trial.components.get("lift")
    if view["lifts"] is None and isinstance(lift, dict):
        lifts = int(bool(lift["success"]))
        view["lifts"], view["attempts"] = lifts, 1
        view["lift_rate_interval"] = list(lift_rate_interval(lifts, 1))
    return view


__all__ = ["StudyRegistry"]
