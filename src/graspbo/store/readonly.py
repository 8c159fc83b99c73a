"""Read-only access to a run store: for readers that must never write to it (the dashboard,
``graspbo runs list|show|export``, ``graspbo report``), and for stores in read-only folders.

:class:`graspbo.store.RunStore` opens a store for writing: it refuses a store whose directory is
not writable, creates a missing file, and takes the write lock while it opens (to create or
upgrade the schema). :class:`ReadOnlyRunStore` opens the file with SQLite's ``mode=ro`` URI
instead and skips those steps. It is a :class:`~graspbo.store.reader.RunReader`, as
:class:`~graspbo.store.RunStore` is, so every read goes through the store's own methods
(:meth:`~graspbo.store.reader.RunReader.list_runs`,
:meth:`~graspbo.store.reader.RunReader.get_run`, :meth:`~graspbo.store.reader.RunReader.trials`,
...) and follows its schema; it has none of the writers.

A store without a ``-wal`` file has no writer: it is opened ``immutable`` (SQLite then reads the
file as it is and creates no ``-wal`` or ``-shm`` file, which a read-only directory would
refuse). A writer that starts later is seen by the next connection, so open one per request.

A store of an older schema is read through a copy in memory upgraded to the current one (the
file is not changed), so its readers see what they would after the upgrade: its sessions
among the sessions, not among the runs.
"""

from __future__ import annotations

import os
import sqlite3
from pathlib import Path

from graspbo.store.errors import StoreError
from graspbo.store.reader import RunReader
from graspbo.store.schema import APPLICATION_ID, SCHEMA_VERSION, upgrade

_SQLITE_HEADER = b"SQLite format 3\x00"

#: Seconds a read waits for a lock held by a writer (a WAL reader waits only during recovery).
READ_TIMEOUT = 5.0


class ReadOnlyRunStore(RunReader):
    """The read methods of a run store (:class:`~graspbo.store.reader.RunReader`) over a
    connection that cannot write.

    Parameters
    ----------
    path : str or Path
        An existing graspbo run store; nothing is created, locked for writing or changed.

    Raises
    ------
    StoreError
        The file is missing, not an SQLite database, another application's database, or of a
        newer schema than this code reads.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.busy_timeout = READ_TIMEOUT
        self._connection = None
        if not self.path.is_file():
            raise StoreError(f"no run store at {self.path}")
        try:
            with self.path.open("rb") as handle:
                header = handle.read(len(_SQLITE_HEADER))
        except OSError as error:
            raise StoreError(f"cannot read run store {self.path}: {error.strerror}") from None
        if header != _SQLITE_HEADER:
            raise StoreError(f"{self.path} is not a graspbo run store (not an SQLite database)")
        wal = self.path.with_name(self.path.name + "-wal").exists()
        uri = f"{self.path.resolve().as_uri()}?mode=ro" + ("" if wal else "&immutable=1")
        try:
            self._connection = sqlite3.connect(uri, uri=True, timeout=READ_TIMEOUT)
            application_id = self._db.execute("PRAGMA application_id").fetchone()[0]
            version = self._db.execute("PRAGMA user_version").fetchone()[0]
        except sqlite3.DatabaseError as error:
            self.close()
            raise StoreError(f"cannot read run store {self.path}: {error}") from None
        if application_id != APPLICATION_ID:
            self.close()
            raise StoreError(f"{self.path} is an SQLite database of another application, "
                             "not a graspbo run store")
        if not 1 <= version <= SCHEMA_VERSION:
            self.close()
            raise StoreError(f"{self.path} has store schema {version}; this graspbo reads "
                             f"schemas 1 to {SCHEMA_VERSION}")
        if version < SCHEMA_VERSION:
            self._read_upgraded_copy(version)

    def _read_upgraded_copy(self, version: int) -> None:
        """Replace the connection by one to a copy in memory upgraded from schema ``version``."""
        copy = sqlite3.connect(":memory:", isolation_level=None)
        try:
            self._db.backup(copy)
            copy.execute("BEGIN")
            upgrade(copy, version)
            copy.execute("COMMIT")
            copy.execute("PRAGMA query_only = ON")  # writes would be lost with the copy
        except (sqlite3.Error, StoreError) as error:
            copy.close()
            self.close()
            raise StoreError(f"cannot read run store {self.path} of schema {version}: "
                             f"{error}") from None
        self.close()
        self._connection = copy


__all__ = ["READ_TIMEOUT", "ReadOnlyRunStore"]
