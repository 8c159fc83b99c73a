"""The sessions of a run store's runs: each invocation of a campaign, apart from its trials."""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import replace
from datetime import UTC, datetime
from typing import Any

from graspbo.store.connection import StoreConnection
from graspbo.store.errors import RunNotFoundError
from graspbo.store.records import SessionRecord, to_json
from graspbo.store.schema import INSERT_SESSION

_SESSION_COLUMNS = "started, wall_time, backend, machine, code, details, sessions.created"


class RunSessions(StoreConnection):
    """The session methods of :class:`graspbo.store.RunStore`, one transaction each."""

    def add_session(self, run_name: str, record: SessionRecord) -> SessionRecord:
        """Commit the session ``record`` as the run ``run_name``'s last; return it as stored.

        A session is bookkeeping, not a trial: a finished run takes sessions too, and they are
        in no export, trial count or run list.

        Raises
        ------
        RunNotFoundError
            No such run.
        ValueError
            ``machine`` or ``details`` is not JSON-serializable with finite numbers.
        """
        if not isinstance(record, SessionRecord):
            raise TypeError(f"add_session expects a SessionRecord, got {type(record).__name__}")
        machine = to_json(record.machine, "session machine")
        details = to_json(record.details, "session details")
        created = datetime.now(UTC).isoformat(timespec="microseconds")
        with self._write() as db:
            row = db.execute("SELECT id FROM runs WHERE name = ?", (run_name,)).fetchone()
            if row is None:
                raise RunNotFoundError(self._missing(run_name))
            db.execute(INSERT_SESSION, (row[0], record.started, record.wall_time,
                                        record.backend, machine, record.code, details, created))
        return replace(record, created=created)

    def sessions(self, run_name: str) -> list[SessionRecord]:
        """The sessions of the run ``run_name``, in the order they were stored."""
        rows = self._rows_of_run("sessions", _SESSION_COLUMNS, run_name)
        return [self._session_from_row(row) for row in rows]

    @staticmethod
    def _session_from_row(row: Sequence[Any]) -> SessionRecord:
        started, wall_time, backend, machine, code, details, created = row
        return SessionRecord(started=started, wall_time=wall_time, backend=backend,
                             machine=json.loads(machine), code=code,
                             details=json.loads(details), created=created)


__all__ = ["RunSessions"]
