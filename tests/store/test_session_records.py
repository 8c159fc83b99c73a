"""Sessions (a campaign's invocations) are stored apart from trials: in no export, trial count
or run list."""

from __future__ import annotations

import io
import json

import pytest

from graspbo.store import RunNotFoundError, RunStore, SessionRecord, TrialRecord


def test_sessions_are_kept_in_order_and_are_not_trials(tmp_path) -> None:
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("objects-5+5", {"kind": "campaign"}, 0)
        store.create_run("objects-5+5/mug/r00", {"kind": "optimize"}, 1)
        store.append_trial("objects-5+5/mug/r00", TrialRecord(index=0, phase="init", x=(0.1,),
                                                              y=0.5))
        store.finish_run("objects-5+5")
        first = store.add_session("objects-5+5", SessionRecord(
            "2024-05-01T10:00:00+00:00", 4.009, "2 local processes",
            machine={"cores": 2}, code="abc1234", details={"tasks_run": 3}))
        store.add_session("objects-5+5", SessionRecord("2024-05-01T11:00:00+00:00", 2.5,
                                                       "1 process"))
        sessions = store.sessions("objects-5+5")
        runs = store.list_runs()
        buffer, table = io.StringIO(), io.StringIO()
        store.export_json(buffer)
        rows = store.export_csv(table)
    assert first.created is not None and sessions[0] == first
    assert [(s.wall_time, s.backend) for s in sessions] == [(4.009, "2 local processes"),
                                                           (2.5, "1 process")]
    assert [(r.name, r.n_trials) for r in runs] == [("objects-5+5", 0),
                                                    ("objects-5+5/mug/r00", 1)]
    assert [t["y"] for run in json.loads(buffer.getvalue())["runs"] for t in run["trials"]] == [
        0.5]
    assert rows == 1 and len(table.getvalue().splitlines()) == 2


def test_a_session_needs_its_run_and_a_wall_time(tmp_path) -> None:
    with RunStore(tmp_path / "runs.db") as store:
        with pytest.raises(RunNotFoundError, match="no run named 'ghost'"):
            store.add_session("ghost", SessionRecord("2024-05-01T10:00:00+00:00", 1.0, "x"))
        with pytest.raises(RunNotFoundError):
            store.sessions("ghost")
    with pytest.raises(ValueError, match="wall_time"):
        SessionRecord("2024-05-01T10:00:00+00:00", -1.0, "x")
