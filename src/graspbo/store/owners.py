"""Who works on a run: the owning process, its heartbeat, and how it ended.

A process that runs an optimization claims the run (its pid and host), beats while it works
and, when it stops before the run is finished (Ctrl-C, an error), says so. A reader can then
tell a run being worked on from one whose process is gone, as Optuna's heartbeat does for its
RDB storage: :func:`run_state` turns a run's status and its owner into what to show; the
store's writers of owners are :class:`graspbo.store.claims.RunOwners`'s.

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


__all__ = [
    "BEAT_INTERVAL",
    "STALE_AFTER",
    "OwnerRecord",
    "RunState",
    "process_exists",
    "run_state",
]
