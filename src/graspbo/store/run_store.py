"""The SQLite run store: runs, their trials and pending trials, each change one transaction."""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from graspbo import __version__
from graspbo.store.errors import (
    DuplicateTrialError,
    PendingNotFoundError,
    RunExistsError,
    RunNotFoundError,
    StoreError,
)
from graspbo.store.export import write_csv, write_json
from graspbo.store.records import PendingRecord, RunRecord, TrialRecord, to_json
from graspbo.store.schema import APPLICATION_ID, SCHEMA_VERSION, create, upgrade

_SQLITE_HEADER = b"SQLite format 3\x00"

#: Seconds a writer waits for another process's write lock before giving up.
DEFAULT_BUSY_TIMEOUT = 60.0

_RUN_COLUMNS = (
    "name, config, seed, status, created, finished, code_version, "
    "(SELECT COUNT(*) FROM trials WHERE trials.run_id = runs.id)"
)
_TRIAL_COLUMNS = "idx, phase, x, pose, y, components, failure, timings, trials.created"
_PENDING_COLUMNS = "idx, phase, x, pose, asked, issued, attempts, optimizer"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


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


class RunStore:
    """Runs, their trials and pending trials in one SQLite file (WAL mode, schema version in
    ``user_version``).

    Storage contract
    ----------------
    - Durability: :meth:`append_trial` returns only after the trial is committed and synced
      (``synchronous=FULL``); a process killed at any point afterwards, ``kill -9`` included,
      loses none of the trials whose append returned. A trial whose append did not return is
      either fully stored or absent, never partial. Tell the optimizer a result only after its
      append returned, and a resumed run neither loses nor re-evaluates a told point.
    - One transaction per change: every method that writes commits all it changes at once or
      nothing. Appending a trial resolves (deletes) the run's pending trial of the same index in
      the same transaction, so a store never holds a pending trial whose trial is stored.
    - Immutable once written: a trial (every field; updates and deletes are refused by the
      schema itself), a run's name, config, seed, creation time and code version. A run's status
      moves ``running -> finished | failed`` and ``failed -> running`` (resuming); a finished run
      accepts no more trials.
    - Uniqueness: run names are unique in the store; trial indices are unique within a run
      (a duplicate index raises :class:`DuplicateTrialError`, the stored trial is kept).
    - Processes: any number of processes may open the same store and read and write at the same
      time, on different runs or on the same run; writes are serialized by SQLite's lock, a
      writer waits up to ``busy_timeout`` seconds for it, then raises :class:`StoreError`.
      Readers never block writers (WAL). The file must be on a local file system (WAL does not
      work over network file systems).
    - Threads: one ``RunStore`` object belongs to the thread that opened it; open one per thread.
    - Refusals leave the file untouched: a non-SQLite or corrupt file, another application's
      database and a store of a newer schema version are checked through a read-only handle
      before anything is written, and raise :class:`StoreError`.
    - Older schemas are upgraded in place when opened, in one transaction (see
      :mod:`graspbo.store.schema`); a store is only ever opened for writing, so a file or
      directory that is not writable is refused (:class:`StoreError`) before it is read or
      upgraded, as before the upgrade existed.

    Parameters
    ----------
    path : str or Path
        The store file; created (with its schema) when missing. Its directory must exist.
    busy_timeout : float
        Seconds to wait for another process's write lock, default :data:`DEFAULT_BUSY_TIMEOUT`.

    Raises
    ------
    StoreError
        The path cannot be written, or the file is not a usable graspbo store.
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

    # -- connection -------------------------------------------------------------------------

    def close(self) -> None:
        """Close the connection; the store object cannot be used afterwards."""
        if self._connection is not None:
            self._connection.close()
            self._connection = None

    def __enter__(self) -> RunStore:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"RunStore({str(self.path)!r})"

    @property
    def _db(self) -> sqlite3.Connection:
        if self._connection is None:
            raise StoreError(f"run store {self.path} is closed")
        return self._connection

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

    # -- runs -------------------------------------------------------------------------------

    @staticmethod
    def _run_from_row(row: Sequence[Any]) -> RunRecord:
        name, config, seed, status, created, finished, code_version, n_trials = row
        return RunRecord(
            name=name,
            config=json.loads(config),
            seed=seed,
            status=status,
            created=created,
            finished=finished,
            code_version=code_version,
            n_trials=n_trials,
        )

    def _find_run(self, db: sqlite3.Connection, name: str) -> RunRecord | None:
        row = db.execute(f"SELECT {_RUN_COLUMNS} FROM runs WHERE name = ?", (name,)).fetchone()
        return None if row is None else self._run_from_row(row)

    def _insert_run(
        self,
        db: sqlite3.Connection,
        name: str,
        config: dict[str, Any],
        seed: int | None,
        code_version: str | None,
    ) -> None:
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"run name must be a non-empty string, got {name!r}")
        if not isinstance(config, dict):
            raise ValueError(f"run config must be a dict, got {type(config).__name__}")
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
            raise ValueError(f"run seed must be an integer or None, got {seed!r}")
        db.execute(
            "INSERT INTO runs (name, config, seed, status, created, finished, code_version) "
            "VALUES (?, ?, ?, 'running', ?, NULL, ?)",
            (name, to_json(config, "run config"), seed, _now(), code_version or __version__),
        )

    def create_run(
        self,
        name: str,
        config: dict[str, Any],
        seed: int | None = None,
        *,
        code_version: str | None = None,
    ) -> RunRecord:
        """Store a new run in state ``running``.

        Parameters
        ----------
        name : str
            Unique run name.
        config : dict
            The run's configuration (JSON values); immutable afterwards.
        seed : int or None
            The run's seed.
        code_version : str or None
            Version of the code; default the installed graspbo version.

        Raises
        ------
        RunExistsError
            A run of that name exists (use :meth:`ensure_run` to continue it).
        """
        with self._write() as db:
            if self._find_run(db, name) is not None:
                raise RunExistsError(
                    f"run {name!r} already exists in {self.path}; choose another name or resume it"
                )
            self._insert_run(db, name, config, seed, code_version)
        return self.get_run(name)

    def ensure_run(
        self,
        name: str,
        config: dict[str, Any],
        seed: int | None = None,
        *,
        code_version: str | None = None,
    ) -> tuple[RunRecord, bool]:
        """Return the run ``name``, creating it when the store has none of that name.

        An existing run is returned as stored (its config and seed are not replaced: the caller
        compares them with the requested ones); a ``failed`` run is set back to ``running``.
        Atomic: two processes ensuring the same name get the same single run.

        Returns
        -------
        run : RunRecord
        created : bool
            Whether the run was created by this call.
        """
        with self._write() as db:
            existing = self._find_run(db, name)
            if existing is None:
                self._insert_run(db, name, config, seed, code_version)
            elif existing.status == "failed":
                db.execute(
                    "UPDATE runs SET status = 'running', finished = NULL WHERE name = ?", (name,)
                )
        return self.get_run(name), existing is None

    def get_run(self, name: str) -> RunRecord:
        """The run ``name``; :class:`RunNotFoundError` when the store has none of that name."""
        run = self._find_run(self._db, name)
        if run is None:
            raise RunNotFoundError(self._missing(name))
        return run

    def _missing(self, name: str) -> str:
        names = [run.name for run in self.list_runs()]
        known = ", ".join(repr(n) for n in names[:10]) if names else "none"
        return f"no run named {name!r} in {self.path} (runs: {known})"

    def list_runs(self) -> list[RunRecord]:
        """Every run, in creation order."""
        rows = self._db.execute(f"SELECT {_RUN_COLUMNS} FROM runs ORDER BY id").fetchall()
        return [self._run_from_row(row) for row in rows]

    def finish_run(self, name: str, status: str = "finished") -> RunRecord:
        """End the run ``name`` with ``status`` ``"finished"`` or ``"failed"``.

        Finishing an already finished run again is a no-op; a finished run cannot become failed.
        """
        if status not in ("finished", "failed"):
            raise ValueError(f"status must be 'finished' or 'failed', got {status!r}")
        with self._write() as db:
            run = self._find_run(db, name)
            if run is None:
                raise RunNotFoundError(f"no run named {name!r} in {self.path}")
            if run.status == "finished":
                if status == "failed":
                    raise StoreError(f"run {name!r} is already finished; it cannot become failed")
                return run
            db.execute(
                "UPDATE runs SET status = ?, finished = ? WHERE name = ?", (status, _now(), name)
            )
        return self.get_run(name)

    # -- trials -----------------------------------------------------------------------------

    def _writable_run_id(self, db: sqlite3.Connection, run_name: str, what: str) -> int:
        """The id of the run ``run_name``, which must exist and not be finished."""
        row = db.execute("SELECT id, status FROM runs WHERE name = ?", (run_name,)).fetchone()
        if row is None:
            raise RunNotFoundError(f"no run named {run_name!r} in {self.path}")
        run_id, status = row
        if status == "finished":
            raise StoreError(f"run {run_name!r} is finished and accepts no more {what}")
        return int(run_id)

    def append_trial(
        self, run_name: str, trial: TrialRecord, *, finish: bool = False
    ) -> TrialRecord:
        """Commit ``trial`` to the run ``run_name`` and return it as stored (``created`` set).

        The run's pending trial of the same index, if there is one, is resolved (deleted) in the
        same transaction, and with ``finish`` the run is finished in it too (as
        :meth:`finish_run`): after a crash at any point the store holds all of these changes or
        none of them.

        Raises
        ------
        RunNotFoundError
            No such run.
        DuplicateTrialError
            The run already has a trial with this index (the stored one is kept).
        StoreError
            The run is finished.
        ValueError
            A field is not JSON-serializable with finite numbers.
        """
        if not isinstance(trial, TrialRecord):
            raise TypeError(f"append_trial expects a TrialRecord, got {type(trial).__name__}")
        values = (
            trial.index,
            trial.phase,
            to_json(list(trial.x), "trial x"),
            None if trial.pose is None else to_json(trial.pose, "trial pose"),
            trial.y,
            to_json(trial.components, "trial components"),
            trial.failure,
            to_json(trial.timings, "trial timings"),
        )
        created = _now()
        with self._write() as db:
            run_id = self._writable_run_id(db, run_name, "trials")
            try:
                db.execute(
                    "INSERT INTO trials (run_id, idx, phase, x, pose, y, components, failure, "
                    "timings, created) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    (run_id, *values, created),
                )
            except sqlite3.IntegrityError:
                raise DuplicateTrialError(
                    f"run {run_name!r} already has trial index {trial.index}; stored trials are "
                    "immutable (continue with the next free index)"
                ) from None
            db.execute("DELETE FROM pending WHERE run_id = ? AND idx = ?", (run_id, trial.index))
            if finish:
                db.execute(
                    "UPDATE runs SET status = 'finished', finished = ? WHERE id = ?",
                    (created, run_id),
                )
        return replace(trial, created=created)

    def trials(self, run_name: str) -> list[TrialRecord]:
        """Every trial of the run ``run_name``, ordered by index."""
        rows = self._db.execute(
            f"SELECT runs.id, {_TRIAL_COLUMNS} FROM runs "
            "LEFT JOIN trials ON trials.run_id = runs.id WHERE runs.name = ? ORDER BY idx",
            (run_name,),
        ).fetchall()
        if not rows:
            raise RunNotFoundError(self._missing(run_name))
        return [self._trial_from_row(row[1:]) for row in rows if row[1] is not None]

    @staticmethod
    def _trial_from_row(row: Sequence[Any]) -> TrialRecord:
        index, phase, x, pose, y, components, failure, timings, created = row
        return TrialRecord(
            index=index,
            phase=phase,
            x=tuple(json.loads(x)),
            y=y,
            components=json.loads(components),
            pose=None if pose is None else json.loads(pose),
            failure=failure,
            timings=json.loads(timings),
            created=created,
        )

    # -- pending trials ---------------------------------------------------------------------

    def pending(self, run_name: str) -> list[PendingRecord]:
        """The pending trials of the run ``run_name`` (handed out, not stored), by index."""
        rows = self._db.execute(
            f"SELECT runs.id, {_PENDING_COLUMNS} FROM runs "
            "LEFT JOIN pending ON pending.run_id = runs.id WHERE runs.name = ? ORDER BY idx",
            (run_name,),
        ).fetchall()
        if not rows:
            raise RunNotFoundError(self._missing(run_name))
        return [self._pending_from_row(row[1:]) for row in rows if row[1] is not None]

    @staticmethod
    def _pending_from_row(row: Sequence[Any]) -> PendingRecord:
        index, phase, x, pose, asked, issued, attempts, optimizer = row
        return PendingRecord(
            index=index,
            phase=phase,
            x=tuple(json.loads(x)),
            pose=json.loads(pose),
            asked=asked,
            issued=issued,
            attempts=attempts,
            optimizer=optimizer,
        )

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
                    f"INSERT INTO pending (run_id, {_PENDING_COLUMNS}) "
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
                f"WHERE run_id = ? AND idx = ? RETURNING {_PENDING_COLUMNS}",
                (float(issued), row[0], index),
            ).fetchall()
            if not updated:
                raise PendingNotFoundError(
                    f"run {run_name!r} has no pending trial {index}; hand out a trial first"
                )
        return self._pending_from_row(updated[0])

    # -- export -----------------------------------------------------------------------------

    def _selected(
        self, run_names: Sequence[str] | None
    ) -> list[tuple[RunRecord, list[TrialRecord]]]:
        runs = self.list_runs() if run_names is None else [self.get_run(n) for n in run_names]
        return [(run, self.trials(run.name)) for run in runs]

    def export_csv(
        self, destination: str | os.PathLike[str] | IO[str], run_names: Sequence[str] | None = None
    ) -> int:
        """Write the trials of ``run_names`` (default all runs) as CSV; return the row count.

        One row per trial; every component, pose field, parameter and timing is its own column
        (see :func:`graspbo.store.export.trial_rows`).
        """
        return write_csv(self._selected(run_names), destination)

    def export_json(
        self, destination: str | os.PathLike[str] | IO[str], run_names: Sequence[str] | None = None
    ) -> int:
        """Write runs ``run_names`` (default all) and their trials as JSON; return trial count."""
        return write_json(self._selected(run_names), destination)


__all__ = ["DEFAULT_BUSY_TIMEOUT", "RunStore"]
