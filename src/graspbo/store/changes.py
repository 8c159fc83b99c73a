"""Deleting and renaming whole runs: a run with its child runs and its folder of files, in one
transaction.

:class:`RunChanges` holds the two writers; the previews they share with the read-only store
(:meth:`~graspbo.store.reader.RunReader.deletion`,
:meth:`~graspbo.store.reader.RunReader.renaming`) and their refusals are
:class:`graspbo.store.reader.RunReader`'s.
"""

from __future__ import annotations

from graspbo.store.connection import StoreConnection
from graspbo.store.records import RunRecord
from graspbo.store.run_files import move_files, remove_files, restore_files, set_files_aside


class RunChanges(StoreConnection):
    """The delete and rename methods of :class:`graspbo.store.RunStore`, one transaction each."""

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
            robustness check and lift tests, :data:`graspbo.store.reader.PART_KINDS`) go with
            it either way.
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


__all__ = ["RunChanges"]
