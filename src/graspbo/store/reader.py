"""The read methods of a run store: runs, trials, pending trials, sessions, exports, and the
previews of a deletion or a renaming.

:class:`RunReader` is the base of both stores: :class:`graspbo.store.ReadOnlyRunStore` is a
reader over a connection that cannot write, and :class:`graspbo.store.RunStore` extends it with
the writers. A reader is opened by one of them, which sets its connection.
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType
from typing import IO, Any, Self

from graspbo.store.errors import ChangeRefusedError, RunExistsError, RunNotFoundError, StoreError
from graspbo.store.export import write_csv, write_json
from graspbo.store.names import FAMILY_SQL, check_run_name
from graspbo.store.owners import OWNER_COLUMNS, owner_from_columns
from graspbo.store.records import PendingRecord, RunRecord, SessionRecord, TrialRecord
from graspbo.store.run_files import check_files_free

_RUN_COLUMNS = (
    "name, config, seed, status, created, finished, code_version, "
    "(SELECT COUNT(*) FROM trials WHERE trials.run_id = runs.id), " + OWNER_COLUMNS
)
_TRIAL_COLUMNS = "idx, phase, x, pose, y, components, failure, timings, trials.created"

#: The columns of a pending trial, in the order of :class:`PendingRecord`'s fields.
PENDING_COLUMNS = "idx, phase, x, pose, asked, issued, attempts, optimizer"
_SESSION_COLUMNS = "started, wall_time, backend, machine, code, details, sessions.created"


#: Config kinds of the child runs that are part of their parent (its robustness check, its
#: lift tests): deleted with it without being asked for.
PART_KINDS = ("robustness", "lift")


class RunReader:
    """The read methods of a run store over its open connection.

    Every method here only reads, so a store opened read-only answers all of them; the writers
    are :class:`graspbo.store.RunStore`'s.

    Attributes
    ----------
    path : Path
        The store file.
    busy_timeout : float
        Seconds to wait for a lock another process holds.
    """

    path: Path
    busy_timeout: float
    _connection: sqlite3.Connection | None

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"{type(self).__name__}({str(self.path)!r})"

    def close(self) -> None:
        """Close the connection; the store object cannot be used afterwards."""
        if self._connection is not None:
            self._connection.close()
            self._connection = None

    @property
    def _db(self) -> sqlite3.Connection:
        if self._connection is None:
            raise StoreError(f"run store {self.path} is closed")
        return self._connection

    def _missing(self, name: str) -> str:
        """The message of a missing run ``name``, naming the store's first runs."""
        names = [row[0] for row in self._db.execute("SELECT name FROM runs ORDER BY id")]
        known = ", ".join(repr(n) for n in names[:10]) if names else "none"
        return f"no run named {name!r} in {self.path} (runs: {known})"

    def _rows_of_run(self, table: str, columns: str, run_name: str) -> list[Sequence[Any]]:
        """The ``columns`` of the rows of ``table`` (``trials``, ``pending``, ``sessions``) of
        the run ``run_name``, ordered by index; :class:`RunNotFoundError` for a missing run."""
        rows = self._db.execute(
            f"SELECT runs.id, {columns} FROM runs "
            f"LEFT JOIN {table} ON {table}.run_id = runs.id WHERE runs.name = ? ORDER BY idx",
            (run_name,),
        ).fetchall()
        if not rows:
            raise RunNotFoundError(self._missing(run_name))
        return [row[1:] for row in rows if row[1] is not None]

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

    # -- trials, pending trials, sessions ---------------------------------------------------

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

    def pending(self, run_name: str) -> list[PendingRecord]:
        """The pending trials of the run ``run_name`` (handed out, not stored), by index."""
        rows = self._rows_of_run("pending", PENDING_COLUMNS, run_name)
        return [self._pending_from_row(row) for row in rows]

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

    def sessions(self, run_name: str) -> list[SessionRecord]:
        """The sessions of the run ``run_name``, in the order they were stored."""
        rows = self._rows_of_run("sessions", _SESSION_COLUMNS, run_name)
        return [self._session_from_row(row) for row in rows]

    @staticmethod
    def _session_from_row(row: Sequence[Any]) -> SessionRecord:
        started, wall_time, backend, machine, code, details, created = row
        return SessionRecord(started=started, wall_time=wall_time, backend=backend,
                             machine=json.loads(machine), code=code,
                             details=json.loads(details), created=created)

    # -- previews of a deletion or a renaming -----------------------------------------------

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
        """The runs :meth:`graspbo.store.RunStore.delete_run` would delete with these arguments
        (the run first), or the refusal it would raise; reads only, so a read-only store
        answers it too."""
        return [run for _, run in self._deletion(self._db, name, recursive, force)]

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
        """The ``(old, new)`` names :meth:`graspbo.store.RunStore.rename_run` would give, or the
        refusal it would raise; reads only, so a read-only store answers it too."""
        return [(run.name, target) for _, run, target in self._renaming(self._db, old, new,
                                                                          force)]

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


__all__ = ["PART_KINDS", "PENDING_COLUMNS", "RunReader"]
