"""The owner writers of a run store: a process claims a run, beats while it works on it and
says when it stops before finishing it (what the states mean: :mod:`graspbo.store.owners`)."""

from __future__ import annotations

import os
import socket
from datetime import UTC, datetime

from graspbo.store.connection import StoreConnection
from graspbo.store.errors import RunNotFoundError
from graspbo.store.names import FAMILY_SQL
from graspbo.store.owners import OwnerRecord, owner_from_columns, run_state


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


#: The running runs of the family ``?1`` (the run and its child runs), with their owners.
_RUNNING_FAMILY = (
    "SELECT runs.id, " + ", ".join(f"owners.{column}" for column in
                                   ("pid", "host", "started", "beat", "ended", "reason"))
    + f" FROM runs LEFT JOIN owners ON owners.run_id = runs.id WHERE {FAMILY_SQL} "
    "AND status = 'running'"
)
#: The family ``?1``'s runs this process (``?2`` on ``?3``) owns and works on.
_OWNED = (
    f"run_id IN (SELECT id FROM runs WHERE {FAMILY_SQL}) AND pid = ?2 AND host = ?3 "
    "AND ended IS NULL"
)


def _claimable(owner: OwnerRecord | None, pid: int, host: str) -> bool:
    """Whether a running run owned by ``owner`` may be claimed by the process ``pid`` of
    ``host``: it has no owner, is its own, or its owner is gone or silent; never a live
    owner's."""
    if owner is None or (owner.pid, owner.host) == (pid, host):
        return True
    return run_state("running", owner, host=host).label in ("interrupted", "stale")


class RunOwners(StoreConnection):
    """The owner methods of :class:`graspbo.store.RunStore`, one transaction each.

    Each acts on a run with its child runs (``name/...``: its robustness check, lift tests),
    which the owner of the run works on too.
    """

    def _me(self, name: str) -> tuple[str, int, str]:
        if self._db.execute("SELECT 1 FROM runs WHERE name = ?", (name,)).fetchone() is None:
            raise RunNotFoundError(self._missing(name))
        return name, os.getpid(), socket.gethostname()

    def claim_run(self, name: str) -> OwnerRecord | None:
        """Make this process the owner of the run ``name`` and of its running child runs,
        replacing owners that are gone or silent, never a live one (another process working
        on the run). Returns the run's owner as claimed, ``None`` when a live owner keeps it
        (or the run is not running)."""
        _, pid, host = me = self._me(name)
        now = _now()
        claimed = None
        with self._write() as db:
            for row in db.execute(_RUNNING_FAMILY, me[:1]).fetchall():
                if not _claimable(owner_from_columns(row[1:]), pid, host):
                    continue
                db.execute("INSERT OR REPLACE INTO owners (run_id, pid, host, started, beat, "
                           "ended, reason) VALUES (?, ?, ?, ?, ?, NULL, NULL)",
                           (row[0], pid, host, now, now))
                if db.execute("SELECT name FROM runs WHERE id = ?", (row[0],)).fetchone()[0] \
                        == name:
                    claimed = OwnerRecord(pid, host, now, now)
        return claimed

    def beat(self, name: str) -> None:
        """Record a heartbeat of the run ``name`` and of its child runs that this process owns,
        and claim its running child runs created since (a check that started)."""
        me = self._me(name)
        now = _now()
        with self._write() as db:
            db.execute(f"UPDATE owners SET beat = ?4 WHERE {_OWNED}", (*me, now))
            db.execute("INSERT OR IGNORE INTO owners (run_id, pid, host, started, beat) "
                       f"SELECT id, ?2, ?3, ?4, ?4 FROM runs WHERE {FAMILY_SQL} "
                       "AND status = 'running' AND id NOT IN (SELECT run_id FROM owners)",
                       (*me, now))

    def release_run(self, name: str, reason: str) -> None:
        """Say that this process stopped working on the run ``name`` (and its child runs)
        before finishing it, because of ``reason`` (``"interrupted"``, ``"failed"``)."""
        me = self._me(name)
        now = _now()
        with self._write() as db:
            db.execute(f"UPDATE owners SET beat = ?4, ended = ?4, reason = ?5 WHERE {_OWNED}",
                       (*me, now, reason))


__all__ = ["RunOwners"]
