"""Trials handed out by ``ask`` and not yet told, kept durably next to the run store's tables.

The run store keeps told trials only; a pending trial must survive a server killed at any
moment, so it lives in the table ``service_pending`` of the same SQLite file, created by this
module (the run store's own schema is untouched; its reader ignores unknown tables).
A row is written and committed before ``ask`` replies, and deleted after its trial was appended
to the store; a row whose trial is already stored (the server died between the two commits) is
stale and dropped when read.
"""

from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from graspbo.store import StoreError

_CREATE = """
CREATE TABLE IF NOT EXISTS service_pending (
    run       TEXT NOT NULL,
    idx       INTEGER NOT NULL CHECK (idx >= 0),
    phase     TEXT NOT NULL CHECK (phase IN ('init', 'bo')),
    x         TEXT NOT NULL,
    pose      TEXT NOT NULL,
    asked     REAL NOT NULL,
    issued    REAL NOT NULL,
    attempts  INTEGER NOT NULL,
    optimizer REAL NOT NULL,
    PRIMARY KEY (run, idx)
)
"""


@dataclass(frozen=True)
class PendingTrial:
    """A trial handed out and not told yet.

    Attributes
    ----------
    run : str
        The study (run) name.
    index : int
        The trial's index in its run.
    phase : {"init", "bo"}
        Initial design point or optimizer proposal.
    x : tuple of float
        The point in the study's space.
    pose : dict
        The decoded world-frame pose (JSON values).
    asked, issued : float
        Unix times of the first and of the latest hand-out.
    attempts : int
        How many times the trial was handed out.
    optimizer : float
        Seconds the optimizer took to propose it.
    """

    run: str
    index: int
    phase: str
    x: tuple[float, ...]
    pose: dict[str, Any]
    asked: float
    issued: float
    attempts: int
    optimizer: float


class PendingTable:
    """The ``service_pending`` table of one store file, through its own connection.

    Parameters
    ----------
    path : Path
        The run store file (already opened and initialized by a :class:`graspbo.store.RunStore`).
    busy_timeout : float
        Seconds to wait for another writer's lock.
    """

    def __init__(self, path: Path, *, busy_timeout: float = 60.0) -> None:
        self.path = path
        try:
            self._db = sqlite3.connect(path, timeout=busy_timeout, isolation_level=None)
            self._db.execute("PRAGMA synchronous = FULL")
            self._db.execute(_CREATE)
        except sqlite3.Error as error:
            raise StoreError(f"cannot open the pending-trial table in {path}: {error}") from None

    def close(self) -> None:
        """Close the connection."""
        self._db.close()

    def get(self, run: str) -> list[PendingTrial]:
        """The pending trials of ``run``, oldest first."""
        rows = self._db.execute(
            "SELECT run, idx, phase, x, pose, asked, issued, attempts, optimizer "
            "FROM service_pending WHERE run = ? ORDER BY idx", (run,)
        ).fetchall()
        return [
            PendingTrial(run=r[0], index=r[1], phase=r[2], x=tuple(json.loads(r[3])),
                         pose=json.loads(r[4]), asked=r[5], issued=r[6], attempts=r[7],
                         optimizer=r[8])
            for r in rows
        ]

    def add(self, trial: PendingTrial) -> None:
        """Commit a new pending trial (raises ``sqlite3.IntegrityError`` if its index is taken)."""
        self._db.execute(
            "INSERT INTO service_pending (run, idx, phase, x, pose, asked, issued, attempts, "
            "optimizer) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (trial.run, trial.index, trial.phase, json.dumps(list(trial.x)),
             json.dumps(trial.pose, sort_keys=True), trial.asked, trial.issued, trial.attempts,
             trial.optimizer),
        )

    def reissue(self, trial: PendingTrial, now: float | None = None) -> PendingTrial:
        """Record that ``trial`` is handed out again; return the updated row."""
        issued = time.time() if now is None else now
        self._db.execute(
            "UPDATE service_pending SET issued = ?, attempts = attempts + 1 "
            "WHERE run = ? AND idx = ?", (issued, trial.run, trial.index),
        )
        return replace(trial, issued=issued, attempts=trial.attempts + 1)

    def remove(self, run: str, index: int) -> None:
        """Forget the pending trial ``index`` of ``run`` (no-op when absent)."""
        self._db.execute("DELETE FROM service_pending WHERE run = ? AND idx = ?", (run, index))
