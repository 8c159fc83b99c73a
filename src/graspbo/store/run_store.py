"""The SQLite run store: runs, their trials, pending trials and sessions, each change one
transaction.

:class:`RunStore` builds on :mod:`graspbo.store.connection` (opening a file, its schema, write
transactions), :mod:`graspbo.store.pending` (the pending-trial methods) and
:mod:`graspbo.store.sessions` (the session methods).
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
from graspbo.store.errors import (
    ChangeRefusedError,
    DuplicateTrialError,
    RunExistsError,
    RunNotFoundError,
    StoreError,
)
from graspbo.store.export import write_csv, write_json
from graspbo.store.names import FAMILY_SQL, check_run_name
from graspbo.store.owners import OWNER_COLUMNS, RunOwners, owner_from_columns
from graspbo.store.pending import PendingTrials
from graspbo.store.records import RunRecord, TrialRecord, to_json
from graspbo.store.run_files import (
    check_files_free,
    move_files,
    remove_files,
    restore_files,
    set_files_aside,
)
from graspbo.store.sessions import RunSessions

_RUN_COLUMNS = (
    "name, config, seed, status, created, finished, code_version, "
    "(SELECT COUNT(*) FROM trials WHERE trials.run_id = runs.id), " + OWNER_COLUMNS
)
_TRIAL_COLUMNS = "idx, phase, x, pose, y, components, failure, timings, trials.created"


#: Config kinds of the child runs that are part of their parent (its robustness check, its
#: lift tests): deleted with it without being asked for.
PART_KINDS = ("robustness", "lift")


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="microseconds")


class RunStore(PendingTrials, RunSessions, RunOwners):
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
      but for a larger budget (:meth:`update_run_config`). A run's status moves ``running ->
      finished | failed``, ``failed -> running`` (resuming) and ``finished -> running`` (a
      larger budget); a finished run accepts no more trials.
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
        name, config, seed, status, created, finished, code_version, n_trials = row[:8]
        return RunRecord(
            name=name,
            config=json.loads(config),
            seed=seed,
            status=status,
            created=created,
            finished=finished,
            code_version=code_version,
            n_trials=n_trials,
            owner=owner_from_columns(row[8:]),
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

    def update_run_config(self, name: str, config: dict[str, Any], *,
                          reopen: bool = False) -> RunRecord:
        """Replace the stored config of the run ``name`` by ``config``; with ``reopen``, a
        finished run is set back to ``running``.

        The one change of a stored run's settings the callers make: a larger budget (``graspbo
        optimize --resume ... --extend-budget``), which must be stored before the trials it
        pays for, so that a crash mid-extension resumes to the new budget.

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

    # -- deleting and renaming whole runs ---------------------------------------------------

    def _family(self, db: sqlite3.Connection, name: str) -> list[tuple[int, RunRecord]]:
        """The run ``name`` and its child runs (``name/...``) with their ids, the run first."""
        rows = db.execute(
            f"SELECT id, {_RUN_COLUMNS} FROM runs WHERE {FAMILY_SQL} ORDER BY name != ?1, id",
            (name,),
        ).fetchall()
        if not rows or rows[0][1] != name:
            raise RunNotFoundError(self._missing(name))
        return [(int(row[0]), self._run_from_row(row[1:])) for row in rows]

    @staticmethod
    def _refuse_running(family: list[tuple[int, RunRecord]], what: str, force: bool) -> None:
        # A run whose process is known to be gone is no longer written to.
        running = [run.name for _, run in family if run.state.label in ("running", "stale")]
        if running and not force:
            raise ChangeRefusedError(
                f"run {running[0]!r} is running, and a process may still be writing to it; "
                f"stop it first, or {what} it anyway (force, --force: a crashed run stays "
                "running)"
            )

    def _deletion(self, db: sqlite3.Connection, name: str, recursive: bool,
                  force: bool) -> list[tuple[int, RunRecord]]:
        family = self._family(db, name)
        children = [run.name for _, run in family[1:]
                    if run.config.get("kind") not in PART_KINDS]
        if children and not recursive:
            shown = ", ".join(repr(n) for n in children[:3]) + (", ..." if len(children) > 3
                                                                 else "")
            raise ChangeRefusedError(
                f"run {name!r} has {len(children)} child run(s) ({shown}); delete them with it "
                "(recursive, --recursive) or keep the run"
            )
        self._refuse_running(family, "delete", force)
        return family

    def deletion(self, name: str, *, recursive: bool = False,
                 force: bool = False) -> list[RunRecord]:
        """The runs :meth:`delete_run` would delete with these arguments (the run first), or
        the refusal it would raise; reads only, so a read-only store answers it too."""
        return [run for _, run in self._deletion(self._db, name, recursive, force)]

    def delete_run(self, name: str, *, recursive: bool = False,
                   force: bool = False) -> list[RunRecord]:
        """Delete the run ``name`` with its trials, pending trials, sessions and folder of files
        (:mod:`graspbo.store.run_files`), in one transaction; return the deleted runs.

        Parameters
        ----------
        name : str
            The run.
        recursive : bool
            Also delete its child runs (``name/...``: a campaign's optimizations); without it
            a run that has any is refused. The children that are part of the run (its
            robustness check and lift tests, :data:`PART_KINDS`) go with it either way.
        force : bool
            Also delete runs still ``running`` (a process may be writing to them); not
            needed for a run whose process is known to be gone (state ``interrupted``).

        Raises
        ------
        RunNotFoundError
            No such run.
        ChangeRefusedError
            The run has child runs (not its parts) and ``recursive`` is false, or a run to
            delete is running and ``force`` is false. Nothing is changed.
        StoreError
            The folder could not be removed (nothing is deleted).
        """
        aside = None
        try:
            with self._write() as db:
                family = self._deletion(db, name, recursive, force)
                marks = ", ".join("?" * len(family))
                ids = [run_id for run_id, _ in family]
                # The trials go after their runs (the schema's trigger), so the foreign keys
                # are checked at the commit.
                db.execute("PRAGMA defer_foreign_keys = ON")
                for table in ("sessions", "pending", "owners", "runs", "trials"):
                    column = "id" if table == "runs" else "run_id"
                    db.execute(f"DELETE FROM {table} WHERE {column} IN ({marks})", ids)
                aside = set_files_aside(self.path, name)  # last: a failure rolls back the rows
        except BaseException:
            restore_files(self.path, name, aside)
            raise
        remove_files(aside)
        return [run for _, run in family]

    def _renaming(self, db: sqlite3.Connection, old: str, new: str,
                  force: bool) -> list[tuple[int, RunRecord, str]]:
        check_run_name(new, "the new run name")
        family = self._family(db, old)
        run = family[0][1]
        if "/" in old:
            raise ChangeRefusedError(f"run {old!r} belongs to run {old.split('/')[0]!r}; "
                                     "rename that run")
        if run.config.get("kind") == "campaign":
            raise ChangeRefusedError(
                f"run {old!r} is a campaign: the configs of its runs name it, so a renamed one "
                "could not be continued; run the campaign again under another name instead"
            )
        self._refuse_running(family, "rename", force)
        taken = db.execute(f"SELECT name FROM runs WHERE {FAMILY_SQL} ORDER BY id LIMIT 1",
                           (new,)).fetchone()
        if taken is not None:
            raise RunExistsError(f"run {taken[0]!r} exists in {self.path}; choose another name")
        check_files_free(self.path, new)
        return [(run_id, record, new + record.name[len(old):]) for run_id, record in family]

    def renaming(self, old: str, new: str, *, force: bool = False) -> list[tuple[str, str]]:
        """The ``(old, new)`` names :meth:`rename_run` would give, or the refusal it would
        raise; reads only, so a read-only store answers it too."""
        return [(run.name, target) for _, run, target in self._renaming(self._db, old, new,
                                                                          force)]

    def rename_run(self, old: str, new: str, *, force: bool = False) -> RunRecord:
        """Rename the run ``old`` to ``new`` with its child runs (``old/...`` becomes
        ``new/...``) and its folder of files, in one transaction; return the renamed run.

        Its trials, pending trials and sessions stay with it; its config (immutable) keeps
        what it said.

        Raises
        ------
        ValueError
            ``new`` is not a valid run name (:func:`graspbo.store.names.check_run_name`).
        RunNotFoundError
            No run ``old``.
        RunExistsError
            A run ``new`` (or one of its future child names), or the folder of ``new``, exists.
        ChangeRefusedError
            ``old`` is a child run or a campaign, or a run to rename is running and ``force``
            is false. Nothing is changed.
        StoreError
            The folder could not be moved (nothing is renamed).
        """
        moved = False
        try:
            with self._write() as db:
                for run_id, _, target in self._renaming(db, old, new, force):
                    db.execute("UPDATE runs SET name = ? WHERE id = ?", (target, run_id))
                move_files(self.path, old, new)  # last: a failure rolls back the names
                moved = True
        except BaseException:
            if moved:
                move_files(self.path, new, old)
            raise
        return self.get_run(new)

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
