"""The on-disk schema of the run store, version :data:`SCHEMA_VERSION`.

The version is kept in SQLite's ``PRAGMA user_version`` and the file is marked as a graspbo store
by ``PRAGMA application_id``. A schema change adds a migration step from the previous version
and bumps the number; a file whose version is higher than this code knows is refused.

Versions
--------
1. Tables ``runs`` and ``trials`` (trials immutable). The HTTP service of that version created
   its own table ``service_pending`` (pending trials keyed by run name) next to them, outside
   the versioned schema.
2. The pending trials belong to the schema: table ``pending``, keyed like ``trials``. The
   migration from 1 copies the rows of a ``service_pending`` table into it, except rows whose
   trial is already stored (left by a version-1 server killed between storing a trial and
   deleting its row; version 1 dropped them when it read them), and drops ``service_pending``.

A new store is created at version 1 and migrated, so every store has gone through the same
steps. :func:`create` and :func:`upgrade` run inside the caller's transaction: an upgrade that
fails changes nothing.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Callable

from graspbo.store.errors import StoreError

SCHEMA_VERSION = 2

#: ``PRAGMA application_id`` of a graspbo store: the ASCII bytes "GRBO".
APPLICATION_ID = 0x4752424F

#: Statements creating the version-1 schema (the first step of :func:`create`).
SCHEMA_V1: tuple[str, ...] = (
    """
    CREATE TABLE runs (
        id           INTEGER PRIMARY KEY,
        name         TEXT NOT NULL UNIQUE,
        config       TEXT NOT NULL,
        seed         INTEGER,
        status       TEXT NOT NULL CHECK (status IN ('running', 'finished', 'failed')),
        created      TEXT NOT NULL,
        finished     TEXT,
        code_version TEXT NOT NULL
    )
    """,
    """
    CREATE TABLE trials (
        run_id     INTEGER NOT NULL REFERENCES runs (id),
        idx        INTEGER NOT NULL CHECK (idx >= 0),
        phase      TEXT NOT NULL CHECK (phase IN ('init', 'bo')),
        x          TEXT NOT NULL,
        pose       TEXT,
        y          REAL NOT NULL,
        components TEXT NOT NULL,
        failure    TEXT,
        timings    TEXT NOT NULL,
        created    TEXT NOT NULL,
        PRIMARY KEY (run_id, idx)
    ) WITHOUT ROWID
    """,
    """
    CREATE TRIGGER trials_are_immutable BEFORE UPDATE ON trials
    BEGIN
        SELECT RAISE(ABORT, 'stored trials are immutable');
    END
    """,
    """
    CREATE TRIGGER trials_are_kept BEFORE DELETE ON trials
    BEGIN
        SELECT RAISE(ABORT, 'stored trials are immutable');
    END
    """,
)


#: Table of the version-2 schema holding the trials handed out and not stored yet.
PENDING_TABLE = """
CREATE TABLE pending (
    run_id    INTEGER NOT NULL REFERENCES runs (id),
    idx       INTEGER NOT NULL CHECK (idx >= 0),
    phase     TEXT NOT NULL CHECK (phase IN ('init', 'bo')),
    x         TEXT NOT NULL,
    pose      TEXT NOT NULL,
    asked     REAL NOT NULL,
    issued    REAL NOT NULL,
    attempts  INTEGER NOT NULL CHECK (attempts >= 1),
    optimizer REAL NOT NULL,
    PRIMARY KEY (run_id, idx)
) WITHOUT ROWID
"""


def _table_exists(db: sqlite3.Connection, name: str) -> bool:
    row = db.execute(
        "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?", (name,)
    ).fetchone()
    return bool(row[0])


def _upgrade_1_to_2(db: sqlite3.Connection) -> None:
    """Create ``pending`` and move the rows of a version-1 ``service_pending`` table into it."""
    db.execute(PENDING_TABLE)
    if not _table_exists(db, "service_pending"):
        return
    orphans = [row[0] for row in db.execute(
        "SELECT DISTINCT run FROM service_pending WHERE run NOT IN (SELECT name FROM runs) "
        "ORDER BY run"
    )]
    if orphans:
        raise StoreError(
            "the store's table service_pending holds pending trials of runs it does not have "
            f"({', '.join(repr(name) for name in orphans[:10])}); delete those rows "
            "(DELETE FROM service_pending WHERE run NOT IN (SELECT name FROM runs)) to upgrade "
            "the store to schema 2. It was left unchanged"
        )
    db.execute(
        "INSERT INTO pending (run_id, idx, phase, x, pose, asked, issued, attempts, optimizer) "
        "SELECT runs.id, old.idx, old.phase, old.x, old.pose, old.asked, old.issued, "
        "old.attempts, old.optimizer FROM service_pending AS old "
        "JOIN runs ON runs.name = old.run "
        "WHERE NOT EXISTS (SELECT 1 FROM trials "
        "WHERE trials.run_id = runs.id AND trials.idx = old.idx)"
    )
    db.execute("DROP TABLE service_pending")


#: ``_UPGRADES[v]`` migrates a store of schema ``v`` to ``v + 1``.
_UPGRADES: dict[int, Callable[[sqlite3.Connection], None]] = {1: _upgrade_1_to_2}


def upgrade(db: sqlite3.Connection, version: int) -> None:
    """Migrate a store of schema ``version`` to :data:`SCHEMA_VERSION`, step by step.

    Runs inside the caller's write transaction; roll it back on an error and nothing changed.

    Raises
    ------
    StoreError
        A step cannot migrate what the file holds (the message says what to fix).
    """
    for step in range(version, SCHEMA_VERSION):
        _UPGRADES[step](db)
    db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")


def create(db: sqlite3.Connection) -> None:
    """Create the current schema in an empty database, inside the caller's write transaction."""
    for statement in SCHEMA_V1:
        db.execute(statement)
    db.execute(f"PRAGMA application_id = {APPLICATION_ID}")
    upgrade(db, 1)
