"""The pending trials of a run store: handed out, not yet stored."""

from __future__ import annotations

import sqlite3

from graspbo.store.connection import StoreConnection
from graspbo.store.errors import DuplicateTrialError, PendingNotFoundError, RunNotFoundError
from graspbo.store.reader import PENDING_COLUMNS
from graspbo.store.records import PendingRecord, to_json


class PendingTrials(StoreConnection):
    """The pending-trial writers of :class:`graspbo.store.RunStore`, one transaction each (the
    reader is :meth:`~graspbo.store.reader.RunReader.pending`)."""

    def add_pending(self, run_name: str, record: PendingRecord) -> PendingRecord:
        """Commit the pending trial ``record`` of the run ``run_name`` and return it.

        Raises
        ------
        RunNotFoundError
            No such run.
        DuplicateTrialError
            The run has a stored or a pending trial of this index already.
        StoreError
            The run is finished.
        ValueError
            The pose is not JSON-serializable with finite numbers.
        """
        if not isinstance(record, PendingRecord):
            raise TypeError(f"add_pending expects a PendingRecord, got {type(record).__name__}")
        x = to_json(list(record.x), "pending x")
        pose = to_json(record.pose, "pending pose")
        with self._write() as db:
            run_id = self._writable_run_id(db, run_name, "pending trials")
            stored = db.execute(
                "SELECT COUNT(*) FROM trials WHERE run_id = ? AND idx = ?", (run_id, record.index)
            ).fetchone()[0]
            if stored:
                raise DuplicateTrialError(
                    f"run {run_name!r} already has trial index {record.index} stored; hand out "
                    "the next free index"
                )
            try:
                db.execute(
                    f"INSERT INTO pending (run_id, {PENDING_COLUMNS}) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (run_id, record.index, record.phase, x, pose, record.asked, record.issued,
                     record.attempts, record.optimizer),
                )
            except sqlite3.IntegrityError:
                raise DuplicateTrialError(
                    f"trial {record.index} of run {run_name!r} is pending already; reissue it "
                    "or store its trial"
                ) from None
        return record

    def reissue_pending(self, run_name: str, index: int, issued: float) -> PendingRecord:
        """Record that the pending trial ``index`` of ``run_name`` is handed out again at Unix
        time ``issued`` (one more attempt); return it as stored.

        Raises
        ------
        RunNotFoundError
            No such run.
        PendingNotFoundError
            The run has no pending trial ``index``.
        """
        with self._write() as db:
            row = db.execute("SELECT id FROM runs WHERE name = ?", (run_name,)).fetchone()
            if row is None:
                raise RunNotFoundError(f"no run named {run_name!r} in {self.path}")
            updated = db.execute(
                f"UPDATE pending SET issued = ?, attempts = attempts + 1 "
                f"WHERE run_id = ? AND idx = ? RETURNING {PENDING_COLUMNS}",
                (float(issued), row[0], index),
            ).fetchall()
            if not updated:
                raise PendingNotFoundError(
                    f"run {run_name!r} has no pending trial {index}; hand out a trial first"
                )
        return self._pending_from_row(updated[0])


__all__ = ["PendingTrials"]
