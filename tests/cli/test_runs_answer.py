"""``graspbo runs best``, and a run's own check and summary following a rename or deletion."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_hardening import graspbo

from graspbo.store import RunStore, TrialRecord
from graspbo.store.run_files import files_dir

#: (trial, y) of the run ``mug``; the best y is trial 1.
YS = ((0, 0.4), (1, 0.9), (2, 0.7), (3, 0.6))
#: Lifts of the check's candidates, 3 attempts each: trial 2 lifts most.
LIFTS = {1: (True, False, False), 2: (True, True, True), 3: (True, True, False)}


def _pose(index: int) -> dict:
    return {"position": [0.01 * index, 0.0, 0.2], "orientation": [0.0, 0.0, 0.0, 1.0],
            "stiffness": None, "params": {"x": 0.01 * index, "y": 0.0, "z": 0.2, "roll": 0.0}}


@pytest.fixture
def store(tmp_path: Path) -> Path:
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        opened.create_run("mug", {"kind": "optimize", "lift_best": True,
                                  "robustness_attempts": 3}, 0)
        for index, y in YS:
            opened.append_trial("mug", TrialRecord(index=index, phase="bo", x=(0.1 * index,),
                                                   y=y, pose=_pose(index)))
        opened.finish_run("mug")
        opened.create_run("mug/robustness", {"kind": "robustness", "run": "mug",
                                             "candidates": list(LIFTS), "attempts": 3,
                                             "perturbation": "some noise"}, 0)
        attempt = 0
        for trial, lifts in LIFTS.items():
            for number, lifted in enumerate(lifts, start=1):
                opened.append_trial("mug/robustness", TrialRecord(
                    index=attempt, phase="init", x=(0.1 * trial,), y=float(lifted),
                    components={"trial": trial, "attempt": number}))
                attempt += 1
        opened.finish_run("mug/robustness")
        opened.create_run("plain", {"kind": "optimize", "robustness_attempts": 0}, 0)
        for index, y in YS:
            opened.append_trial("plain", TrialRecord(index=index, phase="bo", x=(0.0,), y=y,
                                                     pose=_pose(index)))
    return path


def test_runs_best_gives_the_checks_answer_not_the_best_y(store, capfd, monkeypatch):
    code, out, err = graspbo(capfd, monkeypatch, "runs", "best", "mug", "--store", str(store),
                             "--format", "json")
    assert code == 0, err
    answer = json.loads(out)
    assert answer["source"] == "robustness_check"
    assert (answer["trial"], answer["lifts"], answer["attempts"]) == (2, 3, 3)
    assert answer["pose"]["position"] == _pose(2)["position"]
    assert answer["pose"]["quaternion"] == [0.0, 0.0, 0.0, 1.0]
    assert answer["best_y"] == {"trial": 1, "y": 0.9, "phase": "bo"}
    code, out, err = graspbo(capfd, monkeypatch, "runs", "best", "mug", "--store", str(store))
    assert code == 0, err
    assert "trial #2 (bo), y 0.7000, lifts 3 of 3" in out
    assert "0.9000 (trial #1, bo): the highest y, not the answer" in out


def test_runs_best_of_a_run_without_a_check_says_it_is_the_best_y(store, capfd, monkeypatch):
    code, out, err = graspbo(capfd, monkeypatch, "runs", "best", "plain", "--store",
                             str(store), "--format", "json")
    assert code == 0, err
    answer = json.loads(out)
    assert answer["source"] == "best_y" and answer["trial"] == 1 and answer["lifts"] is None
    code, out, _ = graspbo(capfd, monkeypatch, "runs", "best", "plain", "--store", str(store))
    assert "the best y (not checked)" in out


def test_runs_best_of_an_unknown_run_is_one_line_exit_2(store, capfd, monkeypatch):
    code, out, err = graspbo(capfd, monkeypatch, "runs", "best", "nope", "--store", str(store))
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "nope" in err


def test_a_run_is_deleted_with_its_own_check_without_recursive(store, capfd, monkeypatch):
    code, out, err = graspbo(capfd, monkeypatch, "runs", "delete", "mug", "--yes", "--store",
                             str(store))
    assert code == 0, err
    assert out.strip() == "deleted run 'mug' and 1 child run (13 trials)"


def test_rename_makes_the_summary_name_the_new_run_and_paths(store, capfd, monkeypatch):
    folder = files_dir(store, "mug")
    folder.mkdir(parents=True)
    (folder / "best_grasp.png").write_bytes(b"png")
    summary = {"run": "mug", "store": str(store),
               "files": {"best_grasp": str(folder / "best_grasp.png"),
                         "summary": str(folder / "summary.json")}}
    (folder / "summary.json").write_text(json.dumps(summary))
    code, _out, err = graspbo(capfd, monkeypatch, "runs", "rename", "mug", "cup", "--store",
                              str(store))
    assert code == 0, err
    moved = json.loads((files_dir(store, "cup") / "summary.json").read_text())
    assert moved["run"] == "cup"
    for path in moved["files"].values():
        assert Path(path).parent == files_dir(store, "cup")
    assert Path(moved["files"]["best_grasp"]).read_bytes() == b"png"
