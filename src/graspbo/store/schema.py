"""The on-disk schema of the run store, version :data:`SCHEMA_VERSION`.

The version is kept in SQLite's ``PRAGMA user_version`` and the file is marked as a graspbo store
by ``PRAGMA application_id``. A later schema change adds a migration step from the previous
version and bumps the number; a file whose version is higher than this code knows is refused.
"""

from __future__ import annotations

SCHEMA_VERSION = 1

#: ``PRAGMA application_id`` of a graspbo store: the ASCII bytes "GRBO".
APPLICATION_ID = 0x4752424F

#: Statements creating the version-1 schema (run one by one inside a single transaction).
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
