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

import time
from typing import Any

import numpy as np

from graspbo.objective import pose_to_dict
from graspbo.objective.frames import pose_from_dict
from graspbo.robot.report import RobotReport
from graspbo.service.errors import InvalidInputError, StudyConflictError, StudyNotFoundError
from graspbo.service.registry import StudyRegistry
from graspbo.store import PendingRecord, TrialRecord, best_trial


class StudyService(StudyRegistry):
    """Studies in one store file: the registry's (:class:`StudyRegistry`: create, status,
    best, trials, export) with ask and tell; constructed as :class:`StudyRegistry` is (the
    store path, the clock)."""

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


__all__ = ["StudyService"]
