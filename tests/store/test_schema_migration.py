"""Stores of schemas 1 and 2, written by the code of those versions, are upgraded in place when
opened, and read through an upgraded copy when opened read-only."""

from __future__ import annotations

import io
import json
import os
import shutil
import sqlite3
from pathlib import Path

import pytest

from graspbo.service import StudyService
from graspbo.store import SCHEMA_VERSION, PendingRecord, ReadOnlyRunStore, RunStore, StoreError

#: Written by ``data/make_schema_v1_with_pending.py`` with the code of schema 1.
FIXTURE = Path(__file__).with_name("data") / "schema_v1_with_pending.db"

_OLD_PENDING = (
    "SELECT run, idx, phase, x, pose, asked, issued, attempts, optimizer FROM service_pending "
    "ORDER BY run, idx"
)
_NEW_PENDING = (
    "SELECT runs.name, idx, phase, x, pose, asked, issued, attempts, optimizer FROM pending "
    "JOIN runs ON runs.id = pending.run_id ORDER BY runs.name, idx"
)


def _read(path: Path, *queries: str) -> list[list[tuple]]:
    connection = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
    try:
        return [connection.execute(query).fetchall() for query in queries]
    finally:
        connection.close()


def _tables(path: Path) -> list[str]:
    return [row[0] for row in _read(
        path, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")[0]]


def _version(path: Path) -> int:
    return _read(path, "PRAGMA user_version")[0][0][0]


@pytest.fixture
def v1_store(tmp_path: Path) -> Path:
    path = tmp_path / "runs.db"
    shutil.copyfile(FIXTURE, path)
    assert _version(path) == 1 and "service_pending" in _tables(path)
    return path


def _edit(path: Path, *statements: str) -> None:
    """Change the schema-1 file with plain SQL, as that version's code could have left it."""
    connection = sqlite3.connect(path)
    for statement in statements:
        connection.execute(statement)
    connection.commit()
    connection.close()


def test_a_schema_1_store_is_upgraded_in_place_and_loses_nothing(v1_store):
    runs, trials, pending = _read(v1_store, "SELECT * FROM runs ORDER BY id",
                                  "SELECT * FROM trials ORDER BY run_id, idx", _OLD_PENDING)
    assert len(runs) == 3 and len(trials) == 5 and len(pending) == 2

    RunStore(v1_store).close()

    assert _version(v1_store) == SCHEMA_VERSION == 4
    assert _tables(v1_store) == ["owners", "pending", "runs", "sessions", "trials"]
    assert _read(v1_store, "SELECT * FROM runs ORDER BY id",
                 "SELECT * FROM trials ORDER BY run_id, idx", _NEW_PENDING) == [
        runs, trials, pending]
    with RunStore(v1_store) as store:
        assert store.pending("study-a") == [PendingRecord(
            index=3, phase="bo", x=(0.03, -0.02, 0.07, 1.5),
            pose={"position": [0.03, -0.02, 0.07], "orientation": [0.0, 0.0, 0.0, 1.0],
                  "stiffness": None},
            asked=1_700_000_003.0, issued=1_700_000_200.0, attempts=2, optimizer=0.125)]
        assert [row.index for row in store.pending("study-b")] == [0]
        assert store.pending("plain") == []


def test_the_service_continues_a_study_of_an_upgraded_store(v1_store):
    service = StudyService(v1_store)
    assert [row["trial"] for row in service.status("study-a")["pending"]] == [3]
    reply = service.tell("study-a", trial=3, y=1.0)
    assert (reply["trial"], reply["n_told"], reply["best"]["trial"]) == (3, 4, 3)
    assert service.status("study-a")["pending"] == []
    assert [row["trial"] for row in service.status("study-b")["pending"]] == [0]


def test_a_pending_row_of_a_stored_trial_is_not_carried_over(v1_store):
    # A schema-1 server killed between storing trial 1 and deleting its pending row left it.
    _edit(v1_store, "INSERT INTO service_pending SELECT 'study-a', 1, 'init', x, pose, asked, "
                    "issued, 1, optimizer FROM service_pending WHERE run = 'study-a'")
    with RunStore(v1_store) as store:
        assert [row.index for row in store.pending("study-a")] == [3]
        assert [t.index for t in store.trials("study-a")] == [0, 1, 2]


def test_a_schema_1_store_never_used_by_the_service_is_upgraded(v1_store):
    _edit(v1_store, "DROP TABLE service_pending")
    with RunStore(v1_store) as store:
        assert [r.name for r in store.list_runs()] == ["study-a", "study-b", "plain"]
        assert store.pending("study-a") == []
    assert _version(v1_store) == SCHEMA_VERSION


def test_a_failed_upgrade_changes_nothing(v1_store):
    _edit(v1_store, "INSERT INTO service_pending SELECT 'ghost', 0, phase, x, pose, asked, "
                    "issued, attempts, optimizer FROM service_pending WHERE run = 'study-b'")
    before = v1_store.read_bytes()
    with pytest.raises(StoreError, match=r"from schema 1: .*runs it does not have \('ghost'\)"):
        RunStore(v1_store)
    # The pending table had been created when the step failed: it was rolled back with the rest.
    assert v1_store.read_bytes() == before
    assert sorted(p.name for p in v1_store.parent.iterdir()) == ["runs.db"]
    assert _version(v1_store) == 1 and "pending" not in _tables(v1_store)


def test_a_schema_1_store_that_cannot_be_written_is_refused_before_it_is_read(v1_store,
                                                                               monkeypatch):
    # Root may write any file, so the check is made to see what a user sees on a 0444 file.
    access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode: (
        not mode & os.W_OK if Path(path) == v1_store else access(path, mode)))
    before = v1_store.read_bytes()
    with pytest.raises(StoreError, match="not readable and writable"):
        RunStore(v1_store)
    assert v1_store.read_bytes() == before and _version(v1_store) == 1


#: Written by ``data/make_schema_v2_with_sessions.py`` with the code of schema 2.
FIXTURE_V2 = Path(__file__).with_name("data") / "schema_v2_with_sessions.db"

_KEPT_RUNS = "SELECT * FROM runs WHERE name NOT LIKE '%/session-%' ORDER BY id"
_KEPT_TRIALS = ("SELECT trials.* FROM trials JOIN runs ON runs.id = trials.run_id "
                "WHERE runs.name NOT LIKE '%/session-%' ORDER BY run_id, idx")


@pytest.fixture
def v2_store(tmp_path: Path) -> Path:
    path = tmp_path / "runs.db"
    shutil.copyfile(FIXTURE_V2, path)
    assert _version(path) == 2 and "sessions" not in _tables(path)
    return path


def test_a_schema_2_store_moves_its_session_runs_into_sessions(v2_store):
    runs, trials = _read(v2_store, _KEPT_RUNS, _KEPT_TRIALS)
    assert [row[1] for row in runs] == ["objects-5+5", "objects-5+5/chips_can/r00", "plain"]

    with RunStore(v2_store) as store:
        assert [r.name for r in store.list_runs()] == [row[1] for row in runs]
        sessions = store.sessions("objects-5+5")
        buffer = io.StringIO()
        store.export_json(buffer)

    assert _version(v2_store) == SCHEMA_VERSION
    assert _read(v2_store, "SELECT * FROM runs ORDER BY id",
                 "SELECT * FROM trials ORDER BY run_id, idx") == [runs, trials]
    assert [(s.started, s.wall_time, s.backend, s.code) for s in sessions] == [
        ("2024-05-01T10:00:00+00:00", 4.009, "2 local processes", "abc1234"),
        ("2024-05-01T11:00:00+00:00", 2.5, "2 local processes", "abc1234"),
    ]
    assert sessions[0].machine["cores"] >= 1
    assert sessions[0].details == {"reps": 1, "objects": ["chips_can"], "seed": 0,
                                   "tasks_run": 0, "tasks_skipped": 1, "new_trials": 0}
    exported = json.loads(buffer.getvalue())
    assert sorted(t["y"] for run in exported["runs"] for t in run["trials"]) == [0.25, 0.5, 0.75]


def test_a_schema_2_store_is_read_with_its_sessions_without_being_changed(v2_store):
    before = {p.name: p.read_bytes() for p in v2_store.parent.iterdir()}
    with ReadOnlyRunStore(v2_store) as store:
        assert [r.name for r in store.list_runs()] == [
            "objects-5+5", "objects-5+5/chips_can/r00", "plain"]
        assert [s.wall_time for s in store.sessions("objects-5+5")] == [4.009, 2.5]
        with pytest.raises(sqlite3.OperationalError, match="readonly"):
            store._db.execute("DELETE FROM sessions")
    assert {p.name: p.read_bytes() for p in v2_store.parent.iterdir()} == before


def test_a_session_run_whose_campaign_is_missing_stays_a_run(v2_store):
    _edit(v2_store, "UPDATE runs SET name = 'renamed' WHERE name = 'objects-5+5'")
    with RunStore(v2_store) as store:
        names = [r.name for r in store.list_runs()]
        assert store.sessions("renamed") == []
    assert names == ["renamed", "objects-5+5/chips_can/r00",
                     "objects-5+5/session-2024-05-01T10:00:00+00:00",
                     "objects-5+5/session-2024-05-01T11:00:00+00:00",
                     "objects-5+5/session-2024-05-01T12:00:00+00:00", "plain"]
