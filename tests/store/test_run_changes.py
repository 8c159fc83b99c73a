"""Deleting and renaming whole runs: with their trials, pending rows, sessions, child runs and
folder of files, in one transaction; every refusal leaves the store file as it was."""

from __future__ import annotations

import hashlib
import sqlite3
from pathlib import Path

import pytest
from store_helpers import make_trial

from graspbo.store import (
    ChangeRefusedError,
    PendingRecord,
    ReadOnlyRunStore,
    RunExistsError,
    RunNotFoundError,
    RunStore,
    SessionRecord,
    StoreError,
)
from graspbo.store.run_files import files_dir


def _pending(index: int) -> PendingRecord:
    return PendingRecord(index=index, phase="bo", x=(0.1, 0.2, 0.3, 0.4), pose={"p": index},
                         asked=1.0, issued=2.0)


@pytest.fixture
def store(tmp_path: Path, rng) -> Path:
    """``mug`` (finished, 3 trials, a folder of files, child ``mug/robustness``), ``study``
    (running, 1 trial, 1 pending), ``other`` (finished, 2 trials)."""
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        for name, n, finish in (("mug", 3, True), ("mug/robustness", 2, True),
                                ("study", 1, False), ("other", 2, True)):
            opened.create_run(name, {"kind": "optimize"}, 0)
            for index in range(n):
                opened.append_trial(name, make_trial(index, rng), finish=finish and index == n - 1)
        opened.add_pending("study", _pending(1))
        opened.add_session("mug", SessionRecord("2024-01-01T00:00:00+00:00", 4.0, "1 process"))
    folder = files_dir(path, "mug")
    folder.mkdir(parents=True)
    (folder / "best_grasp.png").write_bytes(b"png")
    return path


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _rows(path: Path) -> dict[str, int]:
    connection = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
    try:
        return {table: connection.execute(f"SELECT COUNT(*) FROM {table}").fetchone()[0]
                for table in ("runs", "trials", "pending", "sessions")}
    finally:
        connection.close()


def test_deleting_a_run_takes_its_trials_children_sessions_and_folder(store) -> None:
    with RunStore(store) as opened:
        other = opened.trials("other")
        deleted = opened.delete_run("mug", recursive=True)
        assert [run.name for run in deleted] == ["mug", "mug/robustness"]
        assert [run.name for run in opened.list_runs()] == ["study", "other"]
        assert opened.trials("other") == other
        with pytest.raises(RunNotFoundError):
            opened.sessions("mug")
        # The name is free again, with nothing of the old run.
        opened.create_run("mug", {}, 1)
        assert opened.trials("mug") == [] and opened.sessions("mug") == []
    assert _rows(store) == {"runs": 3, "trials": 3, "pending": 1, "sessions": 0}
    assert not files_dir(store, "mug").exists()
    assert [p.name for p in files_dir(store, "mug").parent.iterdir()] == []


def test_deleting_a_running_study_takes_its_pending_trials_when_forced(store) -> None:
    with RunStore(store) as opened:
        with pytest.raises(ChangeRefusedError, match=r"'study' is running.*force"):
            opened.delete_run("study")
        opened.delete_run("study", force=True)
    assert _rows(store) == {"runs": 3, "trials": 7, "pending": 0, "sessions": 1}


@pytest.mark.parametrize(("call", "error", "words"), [
    (lambda s: s.delete_run("mug"), ChangeRefusedError, "1 child run(s) ('mug/robustness')"),
    (lambda s: s.delete_run("ghost"), RunNotFoundError, "no run named 'ghost'"),
    (lambda s: s.delete_run("mu"), RunNotFoundError, "no run named 'mu'"),
    (lambda s: s.rename_run("mug", "other"), RunExistsError, "run 'other' exists"),
    (lambda s: s.rename_run("other", "mug"), RunExistsError, "run 'mug' exists"),
    (lambda s: s.rename_run("mug", "../up"), ValueError, "letters, digits"),
    (lambda s: s.rename_run("mug", "a/b"), ValueError, "letters, digits"),
    (lambda s: s.rename_run("mug/robustness", "r"), ChangeRefusedError, "rename that run"),
    (lambda s: s.rename_run("study", "s2"), ChangeRefusedError, "'study' is running"),
    (lambda s: s.rename_run("ghost", "g2"), RunNotFoundError, "no run named 'ghost'"),
])
def test_a_refused_change_leaves_the_store_and_the_folders_unchanged(store, call, error,
                                                                     words) -> None:
    before = _digest(store)
    with RunStore(store) as opened:
        expected = opened.list_runs()
        with pytest.raises(error) as refused:
            call(opened)
        assert words in str(refused.value)
        assert opened.list_runs() == expected
    assert _digest(store) == before
    assert (files_dir(store, "mug") / "best_grasp.png").read_bytes() == b"png"


def test_a_read_only_store_previews_a_change_and_its_refusal(store) -> None:
    with ReadOnlyRunStore(store) as opened:
        assert [r.name for r in opened.deletion("mug", recursive=True)] == [
            "mug", "mug/robustness"]
        assert opened.renaming("mug", "cup") == [("mug", "cup"),
                                                 ("mug/robustness", "cup/robustness")]
        with pytest.raises(ChangeRefusedError):
            opened.deletion("mug")


def test_renaming_a_run_moves_its_children_and_folder_and_keeps_its_records(store) -> None:
    with RunStore(store) as opened:
        trials = opened.trials("mug")
        child = opened.trials("mug/robustness")
        renamed = opened.rename_run("mug", "cup")
        assert renamed.name == "cup" and renamed.n_trials == 3
        assert [r.name for r in opened.list_runs()] == ["cup", "cup/robustness", "study", "other"]
        assert opened.trials("cup") == trials and opened.trials("cup/robustness") == child
        assert [s.wall_time for s in opened.sessions("cup")] == [4.0]
        opened.rename_run("study", "study-2", force=True)
        assert [row.index for row in opened.pending("study-2")] == [1]
    assert (files_dir(store, "cup") / "best_grasp.png").read_bytes() == b"png"
    assert not files_dir(store, "mug").exists()


def test_a_rename_onto_a_name_with_children_or_a_folder_is_refused(store) -> None:
    with RunStore(store) as opened:
        opened.create_run("cup/robustness", {}, 0)
        with pytest.raises(RunExistsError, match="'cup/robustness' exists"):
            opened.rename_run("other", "cup")
    files_dir(store, "plate").mkdir()
    before = _digest(store)
    with RunStore(store) as opened, pytest.raises(RunExistsError, match="plate exists"):
        opened.rename_run("other", "plate")
    assert _digest(store) == before


def test_a_folder_that_cannot_be_moved_rolls_the_change_back(store, monkeypatch) -> None:
    def refuse(self: Path, target: Path) -> None:
        raise PermissionError(13, "Permission denied")

    before = _digest(store)
    monkeypatch.setattr(Path, "rename", refuse)
    with RunStore(store) as opened:
        with pytest.raises(StoreError, match=r"cannot remove .*mug: Permission denied"):
            opened.delete_run("mug", recursive=True)
        with pytest.raises(StoreError, match=r"cannot move .*mug: Permission denied"):
            opened.rename_run("mug", "cup")
        assert [r.name for r in opened.list_runs()] == ["mug", "mug/robustness", "study",
                                                        "other"]
    assert _digest(store) == before
    assert (files_dir(store, "mug") / "best_grasp.png").exists()


def test_trials_are_still_immutable_outside_a_deletion_of_their_run(store) -> None:
    connection = sqlite3.connect(store)
    connection.execute("PRAGMA foreign_keys = ON")
    try:
        with pytest.raises(sqlite3.IntegrityError, match="immutable"):
            connection.execute("DELETE FROM trials WHERE run_id = 1")
        with pytest.raises(sqlite3.IntegrityError, match="immutable"):
            connection.execute("UPDATE trials SET y = 2.0 WHERE run_id = 1")
        with pytest.raises(sqlite3.IntegrityError, match="FOREIGN KEY"):
            connection.execute("DELETE FROM runs WHERE name = 'other'")
    finally:
        connection.rollback()
        connection.close()


def test_a_runs_own_check_and_lift_tests_are_deleted_with_it_unasked(tmp_path, rng) -> None:
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        for name, kind in (("mug", "optimize"), ("mug/robustness", "robustness"),
                           ("mug/lift-real", "lift"), ("camp", "campaign"),
                           ("camp/run", "optimize")):
            opened.create_run(name, {"kind": kind}, 0)
            opened.append_trial(name, make_trial(0, rng), finish=True)
        deleted = opened.delete_run("mug")
        assert [run.name for run in deleted] == ["mug", "mug/robustness", "mug/lift-real"]
        with pytest.raises(ChangeRefusedError, match="'camp/run'"):
            opened.delete_run("camp")  # a campaign's runs are runs of their own
        assert [run.name for run in opened.list_runs()] == ["camp", "camp/run"]
