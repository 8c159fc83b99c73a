"""The SQLite run store: runs, their trials and pending trials, each change one transaction.

:class:`RunStore` builds on :mod:`graspbo.store.connection` (opening a file, its schema, write
transactions) and :mod:`graspbo.store.pending` (the pending-trial methods).
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Sequence
from dataclasses import replace
from datetime import UTC, datetime
from types import TracebackType
from typing import IO, Any

from graspbo import __version__
from graspbo.store.errors import DuplicateTrialError, RunExistsError, RunNotFoundError, StoreError
from graspbo.store.export import write_csv, write_json
from graspbo.store.pending import PendingTrials
from graspbo.store.records import RunRecord, TrialRecord, to_json

_RUN_COLUMNS = (
    "name, config, seed, status, created, finished, code_version, "
    "(SELECT COUNT(*) FROM trials WHERE trials.run_id = runs.id)"
)
_TRIAL_COLUMNS = "idx, phase, x, pose, y, components, failure, timings, trials.created"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


class RunStore(PendingTrials):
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
        rows = self._rows_of_run("trials", _TRIAL_COLUMNS, run_name)
        return [self._trial_from_row(row) for row in rows]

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


__all__ = ["RunStore"]
