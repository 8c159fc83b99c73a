"""The sessions of a run store's runs: each invocation of a campaign, apart from its trials."""

from __future__ import annotations

from dataclasses import replace
from datetime import UTC, datetime

from graspbo.store.connection import StoreConnection
from graspbo.store.errors import RunNotFoundError
from graspbo.store.records import SessionRecord, to_json
from graspbo.store.schema import INSERT_SESSION


class RunSessions(StoreConnection):
    """The session writer of :class:`graspbo.store.RunStore` (the reader is
    :meth:`~graspbo.store.reader.RunReader.sessions`)."""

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


__all__ = ["RunSessions"]
