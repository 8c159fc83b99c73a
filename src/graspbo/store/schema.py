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
3. Table ``sessions`` (a campaign's invocations, which schema 2 kept as runs); a run's
   deletion takes its trials.
4. Table ``owners``: the process working on a run (pid, host, its last heartbeat, and how it
   ended), so a run whose process is gone can be told from one still running.

A new store is created at version 1 and migrated, so every store has gone through the same
steps. :func:`create` and :func:`upgrade` run inside the caller's transaction: an upgrade that
fails changes nothing.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable

from graspbo.store.errors import StoreError

SCHEMA_VERSION = 4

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


#: The version-3 trigger keeping trials: deleted only after their run (in its transaction, as
#: the runs' foreign keys require).
TRIALS_KEPT_WITH_THEIR_RUN = """
CREATE TRIGGER trials_are_kept BEFORE DELETE ON trials
WHEN EXISTS (SELECT 1 FROM runs WHERE runs.id = OLD.run_id)
BEGIN
    SELECT RAISE(ABORT, 'stored trials are immutable; only deleting their run removes them');
END
"""

#: Table of the version-3 schema holding the sessions (invocations) of runs.
SESSIONS_TABLE = """
CREATE TABLE sessions (
    run_id    INTEGER NOT NULL REFERENCES runs (id),
    idx       INTEGER NOT NULL CHECK (idx >= 0),
    started   TEXT NOT NULL,
    wall_time REAL NOT NULL CHECK (wall_time >= 0),
    backend   TEXT NOT NULL,
    machine   TEXT NOT NULL,
    code      TEXT,
    details   TEXT NOT NULL,
    created   TEXT NOT NULL,
    PRIMARY KEY (run_id, idx)
) WITHOUT ROWID
"""

#: Appends a session to its run's: the values of every column but ``idx``, which is the next.
INSERT_SESSION = (
    "INSERT INTO sessions (run_id, idx, started, wall_time, backend, machine, code, details, "
    "created) SELECT ?1, COUNT(*), ?2, ?3, ?4, ?5, ?6, ?7, ?8 FROM sessions WHERE run_id = ?1"
)

#: The run config ``kind`` of a campaign's session in schema 2.
_SESSION_RUN_KIND = "campaign_session"


def _move_session_run(db: sqlite3.Connection, run_id: int, campaign_id: int,
                      config: dict[str, object], seed: int | None, created: str) -> None:
    """Store the schema-2 session run ``run_id`` as a session of ``campaign_id``; delete it."""
    trial = db.execute("SELECT y, components, timings FROM trials WHERE run_id = ? "
                       "ORDER BY idx LIMIT 1", (run_id,)).fetchone()
    if trial is not None:
        y, components, timings = trial
        details = {"reps": config.get("reps"), "objects": config.get("objects"), "seed": seed,
                   **json.loads(components)}
        db.execute(
            INSERT_SESSION,
            (campaign_id, str(config.get("started", created)),
             float(json.loads(timings).get("wall", y)), str(config.get("backend", "")),
             json.dumps(config.get("machine") or {}, sort_keys=True), config.get("code"),
             json.dumps(details, sort_keys=True), created),
        )
    db.execute("DELETE FROM pending WHERE run_id = ?", (run_id,))
    db.execute("DELETE FROM runs WHERE id = ?", (run_id,))
    db.execute("DELETE FROM trials WHERE run_id = ?", (run_id,))


def _upgrade_2_to_3(db: sqlite3.Connection) -> None:
    """Create ``sessions``, let a run's deletion take its trials, move the session runs."""
    db.execute(SESSIONS_TABLE)
    db.execute("DROP TRIGGER trials_are_kept")
    db.execute(TRIALS_KEPT_WITH_THEIR_RUN)
    runs = db.execute("SELECT id, name, config, seed, created FROM runs ORDER BY id").fetchall()
    ids = {name: run_id for run_id, name, _config, _seed, _created in runs}
    for run_id, _name, text, seed, created in runs:
        config = json.loads(text)
        if config.get("kind") != _SESSION_RUN_KIND:
            continue
        campaign_id = ids.get(str(config.get("campaign")))
        if campaign_id is not None:
            _move_session_run(db, run_id, campaign_id, config, seed, created)


#: Table of the version-4 schema holding the process that works on a run: one row per run,
#: replaced when another process takes the run over.
OWNERS_TABLE = """
CREATE TABLE owners (
    run_id  INTEGER PRIMARY KEY REFERENCES runs (id),
    pid     INTEGER NOT NULL,
    host    TEXT NOT NULL,
    started TEXT NOT NULL,
    beat    TEXT NOT NULL,
    ended   TEXT,
    reason  TEXT
)
"""


def _upgrade_3_to_4(db: sqlite3.Connection) -> None:
    """Create ``owners`` (runs of older stores have no known owner)."""
    db.execute(OWNERS_TABLE)


#: ``_UPGRADES[v]`` migrates a store of schema ``v`` to ``v + 1``.
_UPGRADES: dict[int, Callable[[sqlite3.Connection], None]] = {
    1: _upgrade_1_to_2, 2: _upgrade_2_to_3, 3: _upgrade_3_to_4,
}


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
