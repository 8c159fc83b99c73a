"""The SQLite run store: runs, their trials, pending trials and sessions, each change one
transaction.

:class:`RunStore` builds on :mod:`graspbo.store.reader` (every read method),
:mod:`graspbo.store.connection` (opening a file, its schema, write transactions),
:mod:`graspbo.store.pending` (the pending-trial writers), :mod:`graspbo.store.sessions` (the
session writer), :mod:`graspbo.store.owners` (the owner writers) and
:mod:`graspbo.store.changes` (deleting and renaming whole runs); it adds the writers of runs
and trials.
"""

from __future__ import annotations

import sqlite3
from dataclasses import replace
from datetime import UTC, datetime
from typing import Any

from graspbo import __version__
from graspbo.store.changes import RunChanges
from graspbo.store.claims import RunOwners
from graspbo.store.errors import DuplicateTrialError, RunExistsError, RunNotFoundError, StoreError
from graspbo.store.pending import PendingTrials
from graspbo.store.records import RunRecord, TrialRecord, to_json
from graspbo.store.sessions import RunSessions


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


class RunStore(PendingTrials, RunSessions, RunOwners, RunChanges):
    """Runs, their trials, pending trials and sessions in one SQLite file (WAL mode, schema
    version in ``user_version``).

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
      schema itself), a session, a run's seed, creation time and code version; a run's config
      but for a larger budget and a check's reach counts (:meth:`update_run_config`). A run's
      status moves ``running -> finished | failed``, ``failed -> running`` (resuming) and
      ``finished -> running`` (a larger budget); a finished run accepts no more trials.
    - Owners: the process working on a run claims it, beats and says when it stops early
      (:mod:`graspbo.store.owners`); :attr:`RunRecord.state` tells a running run from one whose
      process is gone. The owner is bookkeeping, deleted with its run.
    - Whole runs only: :meth:`rename_run` renames a run with its child runs (``<run>/...``) and
      :meth:`delete_run` deletes a run with its trials, pending trials and sessions (its child
      runs only when asked); both refuse a running run unless forced, and move or remove the
      run's folder of files next to the store (:mod:`graspbo.store.run_files`) with it.
      Nothing else changes a name or removes a trial.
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

    def update_run_config(self, name: str, config: dict[str, Any], *,
                          reopen: bool = False) -> RunRecord:
        """Replace the stored config of the run ``name`` by ``config``; with ``reopen``, a
        finished run is set back to ``running``.

        The changes of a stored run's settings the callers make: a larger budget (``graspbo
        optimize --resume ... --extend-budget``), which must be stored before the trials it
        pays for, so that a crash mid-extension resumes to the new budget; and a robustness
        check's reach counts, stored before its first lift.

        Raises
        ------
        RunNotFoundError
            No such run.
        ValueError
            ``config`` is not a dict of JSON values with finite numbers.
        """
        if not isinstance(config, dict):
            raise ValueError(f"run config must be a dict, got {type(config).__name__}")
        text = to_json(config, "run config")
        with self._write() as db:
            if self._find_run(db, name) is None:
                raise RunNotFoundError(self._missing(name))
            db.execute("UPDATE runs SET config = ? WHERE name = ?", (text, name))
            if reopen:
                db.execute("UPDATE runs SET status = 'running', finished = NULL "
                           "WHERE name = ? AND status = 'finished'", (name,))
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


__all__ = ["RunStore"]
