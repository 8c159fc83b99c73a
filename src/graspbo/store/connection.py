"""The connection of a run store: opening a file, its schema, write transactions.

Opening refuses, through a read-only handle and before anything is written, a file that is not a
usable graspbo store; it then creates the schema of an empty file or upgrades an older one (see
:mod:`graspbo.store.schema`). :class:`StoreConnection` holds the connection and its write
transactions for :class:`graspbo.store.RunStore`, which documents the storage contract.
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspbo.store.errors import RunNotFoundError, StoreError
from graspbo.store.reader import RunReader
from graspbo.store.schema import APPLICATION_ID, SCHEMA_VERSION, create, upgrade

_SQLITE_HEADER = b"SQLite format 3\x00"

#: Seconds a writer waits for another process's write lock before giving up.
DEFAULT_BUSY_TIMEOUT = 60.0


def _inspect_existing(path: Path, timeout: float) -> None:
    """Refuse a file that is not a usable graspbo store, reading it through a read-only handle.

    Raises
    ------
    StoreError
        Not an SQLite file, corrupt, another application's database, or a newer schema.
    """
    with path.open("rb") as handle:
        header = handle.read(len(_SQLITE_HEADER))
    if header != _SQLITE_HEADER:
        raise StoreError(
            f"{path} is not a graspbo run store (not an SQLite database); it was left unchanged, "
            "choose another store path"
        )
    # Without a -wal file no connection has the store open, and a plain read-only handle would
    # leave new -wal and -shm files behind; ``immutable`` reads the file as it is and creates
    # nothing. A writer opening it meanwhile writes to a new -wal file: the main file changes only
    # at a checkpoint (its close or 1000 pages later), far from this check's milliseconds.
    wal_exists = path.with_name(path.name + "-wal").exists()
    try:
        uri = f"{path.resolve().as_uri()}?mode=ro" + ("" if wal_exists else "&immutable=1")
        connection = sqlite3.connect(uri, uri=True, timeout=timeout)
        try:
            application_id = connection.execute("PRAGMA application_id").fetchone()[0]
            version = connection.execute("PRAGMA user_version").fetchone()[0]
            n_tables = connection.execute(
                "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'"
            ).fetchone()[0]
            check = connection.execute("PRAGMA quick_check").fetchall()
        finally:
            connection.close()
    except sqlite3.DatabaseError as error:
        raise StoreError(
            f"{path} is corrupt or unreadable ({error}); it was left unchanged"
        ) from None
    if check != [("ok",)]:
        problem = "; ".join(str(row[0]) for row in check[:3])
        raise StoreError(f"{path} is corrupt ({problem}); it was left unchanged")
    if application_id == APPLICATION_ID:
        if version > SCHEMA_VERSION:
            raise StoreError(
                f"{path} was written by a newer graspbo (store schema {version}, this version "
                f"reads up to {SCHEMA_VERSION}); upgrade graspbo to use it. It was left unchanged"
            )
        if version < 1:
            raise StoreError(f"{path} has invalid schema version {version}; left unchanged")
        return
    if application_id != 0 or n_tables > 0:
        raise StoreError(
            f"{path} is an SQLite database of another application, not a graspbo run store; "
            "it was left unchanged, choose another store path"
        )


def _check_writable_location(path: Path) -> None:
    """Refuse a path the store could not be created or written at, with the reason."""
    parent = path.parent
    if path.is_dir():
        raise StoreError(f"cannot use {path} as a run store: it is a directory")
    if not parent.is_dir():
        raise StoreError(f"cannot create run store {path}: directory {parent} does not exist")
    # SQLite creates the -wal and -shm files next to the store, so the directory must be writable.
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StoreError(f"cannot write run store {path}: directory {parent} is not writable")
    if path.exists() and not os.access(path, os.R_OK | os.W_OK):
        raise StoreError(f"cannot write run store {path}: the file is not readable and writable")


class StoreConnection(RunReader):
    """The writable connection of a run store and its write transactions, over the read
    methods of :class:`~graspbo.store.reader.RunReader`; the base of the writers of
    :class:`graspbo.store.RunStore`, whose docstring gives the parameters, the refusals and the
    storage contract.
    """

    def __init__(self, path: str | os.PathLike[str], *, busy_timeout: float = DEFAULT_BUSY_TIMEOUT):
        if not busy_timeout > 0:
            raise ValueError(f"busy_timeout must be positive, got {busy_timeout}")
        self.path = Path(path)
        self.busy_timeout = float(busy_timeout)
        _check_writable_location(self.path)
        if self.path.exists() and self.path.stat().st_size > 0:
            _inspect_existing(self.path, self.busy_timeout)
        self._connection: sqlite3.Connection | None = None
        try:
            connection = sqlite3.connect(
                self.path, timeout=self.busy_timeout, isolation_level=None
            )
        except sqlite3.Error as error:
            raise StoreError(f"cannot open run store {self.path}: {error}") from None
        self._connection = connection
        try:
            self._initialize()
            mode = connection.execute("PRAGMA journal_mode = WAL").fetchone()[0]
            if mode != "wal":
                raise StoreError(f"{self.path}: the file system does not support SQLite WAL mode")
            connection.execute("PRAGMA synchronous = FULL")
            connection.execute("PRAGMA foreign_keys = ON")
        except sqlite3.Error as error:
            self.close()
            raise StoreError(f"cannot open run store {self.path}: {error}") from None
        except StoreError:
            self.close()
            raise

    @contextmanager
    def _write(self) -> Iterator[sqlite3.Connection]:
        """One write transaction holding the store's write lock from its start."""
        db = self._db
        try:
            db.execute("BEGIN IMMEDIATE")
        except sqlite3.OperationalError as error:
            raise StoreError(
                f"run store {self.path} stayed locked by another process for more than "
                f"{self.busy_timeout:g} s ({error})"
            ) from None
        try:
            yield db
        except BaseException:
            db.execute("ROLLBACK")
            raise
        db.execute("COMMIT")

    def _initialize(self) -> None:
        """Create the schema in an empty file; upgrade an older one; check an existing one."""
        with self._write() as db:
            application_id = db.execute("PRAGMA application_id").fetchone()[0]
            version = db.execute("PRAGMA user_version").fetchone()[0]
            if application_id == APPLICATION_ID and version == SCHEMA_VERSION:
                return
            if application_id == APPLICATION_ID and 1 <= version < SCHEMA_VERSION:
                try:
                    upgrade(db, version)
                except StoreError as error:
                    raise StoreError(
                        f"cannot upgrade run store {self.path} from schema {version}: {error}"
                    ) from None
                return
            n_tables = db.execute(
                "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table'"
            ).fetchone()[0]
            if application_id != 0 or version != 0 or n_tables > 0:
                raise StoreError(
                    f"{self.path} changed while opening and is not a graspbo store of schema "
                    f"{SCHEMA_VERSION} (application id {application_id}, version {version})"
                )
            create(db)

    def _writable_run_id(self, db: sqlite3.Connection, run_name: str, what: str) -> int:
        """The id of the run ``run_name``, which must exist and not be finished."""
        row = db.execute("SELECT id, status FROM runs WHERE name = ?", (run_name,)).fetchone()
        if row is None:
            raise RunNotFoundError(f"no run named {run_name!r} in {self.path}")
        run_id, status = row
        if status == "finished":
            raise StoreError(f"run {run_name!r} is finished and accepts no more {what}")
        return int(run_id)


__all__ = ["DEFAULT_BUSY_TIMEOUT", "StoreConnection"]
