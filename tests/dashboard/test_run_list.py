"""The run list's rows, the comparison of runs, the downloads and the trials that cannot be
pictured, as the dashboard's endpoints return them."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
from fake_runs import write_varied_store
from fastapi.testclient import TestClient
from made_runs import CAMPAIGN, CHECKED_RUN, write_checked_run

from graspbo.dashboard import create_app
from graspbo.experiments.results import best_so_far_band
from graspbo.optimize.answer import run_answer
from graspbo.outcome import INFEASIBLE_REASONS
from graspbo.store import ReadOnlyRunStore


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("varied") / "runs.db"
    write_varied_store(path)
    return path


def test_a_check_is_no_row_its_parent_carries_the_answers_lifts(made_store: Path) -> None:
    rows = {r["name"]: r for r in TestClient(create_app(made_store)).get("/api/runs")
            .json()["runs"]}
    assert f"{CHECKED_RUN}/robustness" not in rows
    assert not any(r["kind"] == "robustness" for r in rows.values())
    with ReadOnlyRunStore(made_store) as reader:
        answer = run_answer(reader, CHECKED_RUN)
    assert answer.check is not None
    assert rows[CHECKED_RUN]["check"] == {"state": "finished", "trial": answer.trial.index,
                                          "lifts": 4, "attempts": 5, "other_engine": None,
                                          "other_lifts": None, "other_attempts": None,
                                          "test": "lift"}


def test_a_check_in_both_engines_gives_the_row_the_answers_lifts_in_each(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    report = write_checked_run(store, "both", other=True)
    rows = {r["name"]: r for r in TestClient(create_app(store)).get("/api/runs").json()["runs"]}
    assert report.answer is not None and report.answer.other_lifts == 5
    assert rows["both"]["check"] == {"state": "finished", "trial": report.answer.trial,
                                     "lifts": report.answer.lifts, "attempts": 5,
                                     "other_engine": "mujoco", "other_lifts": 5,
                                     "other_attempts": 5, "test": "lift"}


def test_rows_name_object_mode_strategy_and_state(store: Path) -> None:
    rows = {r["name"]: r for r in TestClient(create_app(store)).get("/api/runs")
            .json()["runs"]}
    assert [rows["drill-arm"][k] for k in ("object", "mode", "strategy")] == [
        "power_drill", "arm", "paper"]
    assert [rows["mug-free"][k] for k in ("object", "mode", "strategy")] == [
        "mug", "free", None]
    assert (rows["stopped"]["status"], rows["stopped"]["state"]) == ("running", "interrupted")
    assert rows["stopped"]["state_text"].startswith("interrupted by Ctrl-C at ")
    assert rows["robot-study"]["state"] == "running"  # no owner: a study waits for a robot


def test_rows_name_the_robot_the_paper_s_for_runs_stored_before_robots_were_data(
        tmp_path: Path) -> None:
    from graspbo.store import RunStore

    path = tmp_path / "runs.db"
    with RunStore(path) as writing:
        writing.create_run("old", {"kind": "optimize", "object": "mug", "mode": "free"})
        writing.create_run("panda", {"kind": "optimize", "object": "mug", "mode": "arm",
                                     "robot": "panda"})
        writing.create_run("study", {"kind": "study"})
    rows = {r["name"]: r for r in TestClient(create_app(path)).get("/api/runs")
            .json()["runs"]}
    assert (rows["old"]["robot"], rows["panda"]["robot"], rows["study"]["robot"]) == (
        "clash", "panda", None)


def test_runs_compared_each_and_grouped_with_the_reports_band(store: Path) -> None:
    client = TestClient(create_app(store))
    names = ["drill-arm", "drill-arm-2", "drill-arm-3", "mug-free"]
    each = client.get("/api/compare", params={"name": names}).json()
    assert [r["name"] for r in each["runs"]] == names and each["groups"] == []
    with ReadOnlyRunStore(store) as reader:
        curves = {n: np.maximum.accumulate([t.y for t in reader.trials(n)]) for n in names}
    for run in each["runs"]:
        assert run["best_so_far"] == curves[run["name"]].tolist()
    grouped = client.get("/api/compare", params={"name": names, "group": "object"}).json()
    drills, mugs = grouped["groups"]
    assert (drills["label"], drills["n_runs"], drills["band"]) == ("power_drill", 3, True)
    assert (mugs["label"], mugs["n_runs"], mugs["band"]) == ("mug", 1, False)
    band = best_so_far_band([curves[n] for n in names[:3]])
    points = np.array(drills["points"])
    assert points[:, 0].tolist() == list(range(6))  # the shortest run's trials, from 0
    np.testing.assert_allclose(points[:, 1:], np.column_stack([band.mean, band.lower,
                                                               band.upper]))
    assert client.get("/api/compare", params={"name": names, "group": "colour"}
                      ).status_code == 422
    assert client.get("/api/compare", params={"name": ["nope"]}).status_code == 404


def test_a_campaigns_optimizations_are_compared_by_cell(made_store: Path) -> None:
    view = TestClient(create_app(made_store)).get(
        "/api/compare", params={"campaign": CAMPAIGN.name, "group": "cell"}).json()
    assert len(view["runs"]) == 16  # 4 metrics x (paper's, robust) x 2 repetitions
    assert all(run["group"] == run["name"].rpartition("/")[0] for run in view["runs"])
    assert len(view["groups"]) == 8
    assert all(g["n_runs"] == 2 and g["band"] is False and len(g["points"]) == 3
               for g in view["groups"])


def test_trials_download_as_the_stores_csv_and_a_run_as_its_summary(store: Path) -> None:
    client = TestClient(create_app(store))
    reply = client.get("/api/trials.csv", params={"name": ["mug-free", "drill-arm"]})
    assert reply.status_code == 200 and reply.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(reply.text)))
    assert [r["run"] for r in rows] == ["mug-free"] * 12 + ["drill-arm"] * 8
    assert rows[1]["failure"] == "workbench_collision"
    summary = client.get("/api/summary", params={"name": "mug-free"}).json()
    assert summary["run"]["name"] == "mug-free" and summary["n_trials"] == 12
    assert summary["answer"]["source"] == "best_y"
    assert summary["infeasible"] == {"workbench_collision": 1, "outside_capability_map": 1}
    assert summary["failed"] == {"no_contact": 1}


def test_infeasible_poses_are_not_pictured(store: Path, tmp_path: Path) -> None:
    client = TestClient(create_app(store, picture_cache=tmp_path))
    view = client.get("/api/run", params={"name": "mug-free"}).json()
    table = view["trials"]["table"]
    infeasible = [row[0] for row in table["rows"] if row[3] in INFEASIBLE_REASONS]
    assert infeasible == [1, 5]
    assert view["trials"]["no_picture"] == infeasible
    assert view["pictures"] is None  # the mug of pybullet_data: a world that can be built
    reply = client.get("/runs/mug-free/trials/5/picture.png")
    assert reply.status_code == 404
    assert "infeasible pose (outside_capability_map)" in reply.json()["detail"]
    study = client.get("/api/run", params={"name": "robot-study"}).json()
    assert study["pictures"].startswith("run 'robot-study' is a study run")
