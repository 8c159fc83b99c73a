"""Studies over a run store: create, ask, tell, status; the service layer behind the HTTP API.

A study is a run of the :class:`graspbo.store.RunStore` whose config has ``kind = "study"``; its
told trials are the run's trials and the trial handed out and not yet told is the run's pending
trial (:meth:`graspbo.store.RunStore.pending`), each change committed in one store transaction
before a reply (a told trial, the removal of its pending row and, for the last trial, the end
of the run together). Nothing else is kept: the optimizer of a study is replayed from the stored
trials (:class:`graspbo.service.study_state.StudyState`).

A study has at most ``max_pending`` pending trials (default 1: sequential, as on one real
robot; more let several robots or simulators share it, each proposal fantasizing the others, see
:mod:`graspbo.service.study_state`). ``ask`` hands a pending trial out again (same index, same
pose) once ``pending_timeout`` seconds have passed since it was last handed out, or when the
caller asks for the pending work (``reissue``: the one handed out longest ago); otherwise it
hands out a new trial while fewer than ``max_pending`` are pending and the budget is not all
told or pending, and refuses. Pending trials may be told in any order. A told trial is
immutable: a second ``tell`` of it is refused.

Threads: one :class:`StudyService` may be called from many threads; each thread gets its own
store connection, and the calls on one study are serialized by a per-study lock.
"""

from __future__ import annotations

import io
import threading
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from graspbo.objective import pose_to_dict
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.answer import run_answer
from graspbo.optimize.config import settings_differences
from graspbo.optimize.robustness import lift_rate_interval
from graspbo.robot.report import RobotReport
from graspbo.service.config import STUDY_KIND, StudyConfig
from graspbo.service.errors import InvalidInputError, StudyConflictError, StudyNotFoundError
from graspbo.service.study_state import StudyState
from graspbo.store import (
    PendingRecord,
    RunExistsError,
    RunNotFoundError,
    RunStore,
    TrialRecord,
    best_trial,
)


class StudyService:
    """Studies in one store file.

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
    def _change_budget(store: RunStore, name: str, stored: StudyConfig, given: StudyConfig,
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

    # -- ask / tell --------------------------------------------------------------------------

    def ask(self, name: str, *, reissue: bool = False) -> dict[str, Any]:
        """Hand out the next trial of the study (or a pending one again, see the module).

        Raises
        ------
        StudyNotFoundError
            No such study.
        StudyConflictError
            Every remaining trial of the study is told or pending, or ``max_pending`` trials are
            pending within their timeout and ``reissue`` is false.
        """
        store = self._store()
        with self._lock(name):
            study = self._study(store, name)
            config = study.config
            trials = store.trials(name)
            pending = sorted(store.pending(name), key=lambda row: (row.issued, row.index))
            now = self.clock()
            if pending and (reissue or now - pending[0].issued >= config.pending_timeout):
                row = store.reissue_pending(name, pending[0].index, now)
                return study.ask_view(name, row, True, len(trials))
            if len(trials) >= config.n_trials:
                raise StudyConflictError(
                    f"study {name!r} is complete ({len(trials)} of {config.n_trials} trials "
                    "told); read its best trial"
                )
            if len(trials) + len(pending) >= config.n_trials:
                raise StudyConflictError(
                    f"the last {len(pending)} trial(s) of study {name!r} are pending; tell them, "
                    "or ask with reissue to get one again"
                )
            if len(pending) >= config.max_pending:
                oldest = pending[0]
                raise StudyConflictError(
                    f"trial {oldest.index} of study {name!r} is pending (handed out "
                    f"{now - oldest.issued:.0f} s ago; {len(pending)} pending, at most "
                    f"{config.max_pending}); tell it, or ask with reissue to get it again (it is "
                    f"handed out again by itself after {config.pending_timeout:g} s)"
                )
            start = time.perf_counter()
            x, phase = study.propose(trials, pending)
            seconds = time.perf_counter() - start
            pose = config.decode(study.pose_space, x)
            index = 1 + max([t.index for t in trials] + [row.index for row in pending],
                            default=-1)
            row = store.add_pending(name, PendingRecord(
                index=index, phase=phase, x=tuple(float(v) for v in x),
                pose=pose_to_dict(pose), asked=now, issued=now, attempts=1, optimizer=seconds,
            ))
            return study.ask_view(name, row, False, len(trials))

    def tell(
        self,
        name: str,
        *,
        trial: int | None = None,
        x: list[float] | None = None,
        report: RobotReport | None = None,
        y: float | None = None,
        seconds: float | None = None,
    ) -> dict[str, Any]:
        """Tell the result of a trial: a robot report (scored here) or a ready ``y``.

        Parameters
        ----------
        name : str
            The study.
        trial : int or None
            The index of a pending trial; ``None`` with ``x`` tells a point the client chose.
        x : list of float or None
            A point of the study's space (only without ``trial``).
        report : RobotReport or None
            What the robot measured; exactly one of ``report`` and ``y``.
        y : float or None
            A ready objective value.
        seconds : float or None
            Robot time of the trial, recorded in its timings (default the report's wall time).

        Raises
        ------
        StudyNotFoundError
            No such study, or ``trial`` was never handed out.
        StudyConflictError
            ``trial`` was already told, the study is complete, or ``x`` is told while a trial is
            pending.
        InvalidInputError
            ``x`` outside the space, a report that does not fit the hand; nothing is written.
        """
        if (report is None) == (y is None):
            raise InvalidInputError(("body",), "give exactly one of 'report' and 'y'")
        if (trial is None) == (x is None):
            raise InvalidInputError(("body",), "give exactly one of 'trial' and 'x'")
        store = self._store()
        with self._lock(name):
            study = self._study(store, name)
            config = study.config
            trials = store.trials(name)
            pending = store.pending(name)
            if trial is not None:
                row = self._pending_row(name, trial, trials, pending)
                point, phase, pose = np.array(row.x), row.phase, pose_from_dict(row.pose)
                optimizer_seconds, asked = row.optimizer, row.asked
            else:
                if pending:
                    raise StudyConflictError(
                        f"trial {pending[0].index} of study {name!r} is pending; tell it before "
                        "telling a point of your own"
                    )
                point = study.checked_point(x)
                phase = study.synchronized_optimizer(trials).next_phase
                pose, optimizer_seconds, asked = config.decode(study.pose_space, point), 0.0, None
            if len(trials) >= config.n_trials:
                raise StudyConflictError(f"study {name!r} is complete; it accepts no trial")
            components, value, failure = study.score(report, y)
            robot_seconds = seconds if seconds is not None else (
                report.wall_time if report is not None else 0.0)
            timings = {"optimizer": optimizer_seconds, "robot": robot_seconds}
            if asked is not None:
                timings["turnaround"] = max(0.0, self.clock() - asked)
            index = trial if trial is not None else len(trials)
            in_order = all(told.index < index for told in trials)
            complete = len(trials) + 1 >= config.n_trials
            record = store.append_trial(name, TrialRecord(
                index=index, phase=phase, x=tuple(float(v) for v in point), y=value,
                components=components, pose=pose_to_dict(pose), failure=failure,
                timings=timings,
            ), finish=complete)
            trials.append(record)
            optimizer = study.optimizer
            if not in_order:
                # Told before a pending trial of a lower index: the optimizer is rebuilt in
                # index order, as after a restart, so that the proposals are a function of the
                # stored trials (the order of the data changes roundings, and they can grow).
                study.optimizer = None
            elif optimizer is not None and optimizer.n_observations == len(trials) - 1:
                optimizer.tell(point, value)
            best = best_trial(trials)
            return {
                "study": name, "trial": index, "y": value, "components": components,
                "n_told": len(trials), "n_trials": config.n_trials, "complete": complete,
                "best": study.trial_view(best),
            }

    def _pending_row(self, name: str, trial: int, trials: list[TrialRecord],
                     pending: list[PendingRecord]) -> PendingRecord:
        for told in trials:
            if told.index == trial:
                raise StudyConflictError(
                    f"trial {trial} of study {name!r} was already told (y = {told.y:g}, at "
                    f"{told.created}); a told trial is immutable"
                )
        for row in pending:
            if row.index == trial:
                return row
        raise StudyNotFoundError(
            f"study {name!r} has no pending trial {trial}; ask for a trial first"
        )


def _answer(store: RunStore, name: str, names: tuple[str, ...]) -> dict[str, Any]:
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
        view.update(lifts=lifts, attempts=1, lift_rate_interval=list(lift_rate_interval(lifts, 1)))
    return view
