"""Who works on a run: the owning process, its heartbeat, and how it ended.

A process that runs an optimization claims the run (its pid and host), beats while it works
and, when it stops before the run is finished (Ctrl-C, an error), says so. A reader can then
tell a run being worked on from one whose process is gone, as Optuna's heartbeat does for its
RDB storage: :func:`run_state` turns a run's status and its owner into what to show.

The state of a ``running`` run, in order:

- ``interrupted``: its owner said it stopped (``ended``), or the owner is a process of this
  host that no longer exists;
- ``stale``: its owner has not beaten for :data:`STALE_AFTER` seconds (another host's process,
  or a process stuck in a call that never returns);
- ``running``: otherwise, and for runs with no owner (made by older versions, or by the service,
  whose studies wait for a robot rather than a process).
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any, Literal

from graspbo.store.connection import StoreConnection
from graspbo.store.errors import RunNotFoundError
from graspbo.store.names import FAMILY_SQL

#: Seconds between two heartbeats of a working process.
BEAT_INTERVAL = 10.0
#: Seconds without a heartbeat after which a running run is stale: several missed beats, so
#: a loaded machine's late beat does not make a live run look dead.
STALE_AFTER = 6 * BEAT_INTERVAL

RunStateLabel = Literal["running", "finished", "failed", "interrupted", "stale"]


@dataclass(frozen=True)
class OwnerRecord:
    """The process that works (or worked) on a run.

    Attributes
    ----------
    pid : int
        Its process id.
    host : str
        The host it runs on (``socket.gethostname()``).
    started, beat : str
        UTC times (ISO 8601) it claimed the run and last beat.
    ended : str or None
        UTC time it stopped working on the run without finishing it; ``None`` while it works.
    reason : str or None
        Why it stopped (``"interrupted"``: Ctrl-C or a signal; ``"failed"``: an error).
    """

    pid: int
    host: str
    started: str
    beat: str
    ended: str | None = None
    reason: str | None = None


@dataclass(frozen=True)
class RunState:
    """What a run is doing, for people: ``label`` and one phrase ``text``."""

    label: RunStateLabel
    text: str


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


def _shown(iso: str) -> str:
    """An ISO time as people read it: ``2026-12-24 01:02:03 UTC``."""
    return datetime.fromisoformat(iso).astimezone(UTC).strftime("%Y-%m-%d %H:%M:%S UTC")


def process_exists(pid: int) -> bool:
    """Whether a process of id ``pid`` exists on this host (of any user)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def run_state(status: str, owner: OwnerRecord | None, *, now: datetime | None = None,
              host: str | None = None,
              exists: Callable[[int], bool] = process_exists) -> RunState:
    """The state of a run of ``status`` whose owner is ``owner`` (see the module docstring).

    Parameters
    ----------
    status : {"running", "finished", "failed"}
        The stored status.
    owner : OwnerRecord or None
        Its owner, if one claimed it.
    now : datetime or None
        The time to judge the heartbeat at (default: now, UTC).
    host : str or None
        This host's name (default ``socket.gethostname()``): only its processes can be looked
        up.
    exists : callable
        Whether a process id exists on this host (default :func:`process_exists`).
    """
    if status == "finished":
        return RunState("finished", "finished")
    if status == "failed":
        return RunState("failed", "failed")
    if owner is None:
        return RunState("running", "running")
    if owner.ended is not None:
        why = owner.reason or "stopped"
        return RunState("interrupted", f"{why} at {_shown(owner.ended)}")
    if owner.host == (host or socket.gethostname()) and not exists(owner.pid):
        return RunState("interrupted", f"interrupted: its process (pid {owner.pid}) is gone "
                                       f"since {_shown(owner.beat)} at the latest")
    beat = datetime.fromisoformat(owner.beat)
    silence = ((now or datetime.now(UTC)) - beat).total_seconds()
    if silence > STALE_AFTER:
        return RunState("stale", f"stale since {_shown(owner.beat)} (pid {owner.pid} on "
                                 f"{owner.host})")
    return RunState("running", f"running (pid {owner.pid} on {owner.host})")


#: The owner columns of a run, as scalar subqueries of a query over ``runs``.
OWNER_COLUMNS = ", ".join(
    f"(SELECT {column} FROM owners WHERE owners.run_id = runs.id)"
    for column in ("pid", "host", "started", "beat", "ended", "reason"))


def owner_from_columns(values: Sequence[Any]) -> OwnerRecord | None:
    """The :class:`OwnerRecord` of the :data:`OWNER_COLUMNS` ``values`` (``None``: no owner)."""
    pid, host, started, beat, ended, reason = values
    if pid is None:
        return None
    return OwnerRecord(int(pid), str(host), str(started), str(beat), ended, reason)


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


__all__ = [
    "BEAT_INTERVAL",
    "STALE_AFTER",
    "OwnerRecord",
    "RunOwners",
    "RunState",
    "process_exists",
    "run_state",
]
