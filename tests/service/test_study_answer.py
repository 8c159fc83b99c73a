"""Issue 32, defect 1: a study's status leads with its answer (the grasp to execute: trial, pose
as position + quaternion and as parameters, y, the robot's lift test of it), which for a study,
having no robustness check, is its best-y trial and says so; ``graspbo status`` shows it first."""

from __future__ import annotations

import json

import pytest
from service_harness import BOX_STUDY, Server
from typer.testing import CliRunner

from graspbo.cli import app


def _quiet_report(lift: dict | None) -> dict:
    """A report of a hand that touched nothing (a low y), with a lift test's result."""
    return {"fingertips": [], "colliding_links": ["thumb_proximal"], "lift": lift}


@pytest.fixture(scope="module")
def study(shared_server: Server) -> str:
    """Trial 0 told with a dropped lift, 1 with y -0.5, 2 the best (y 0.9, no lift test)."""
    client = shared_server.client()
    client.create_study("answered", n_init=4, iterations=0, optimizer="sobol", **BOX_STUDY)
    client.tell("answered", client.ask("answered")["trial"], report=_quiet_report(
        {"success": False, "rise": 0.0, "slip": 0.02, "reason": "dropped"}))
    client.tell("answered", client.ask("answered")["trial"], y=-0.5)
    client.tell("answered", client.ask("answered")["trial"], y=0.9)
    return "answered"


def test_the_status_leads_with_the_best_y_answer_and_its_pose(shared_server: Server,
                                                             study: str) -> None:
    status = shared_server.client().status(study)
    assert next(iter(status)) == "answer"
    answer, best = status["answer"], status["best"]
    assert answer["source"] == "best_y" and answer["best_y"] == {"trial": 2, "y": 0.9,
                                                                 "phase": "init"}
    assert (answer["trial"], answer["y"], answer["phase"]) == (2, 0.9, "init")
    world = best["pose"]["world"]
    assert answer["pose"] == {"position": world["position"], "quaternion": world["orientation"],
                              "params": best["params"]}
    assert list(answer["pose"]["params"]) == ["x", "y", "z", "roll"]
    assert answer["lifts"] is answer["attempts"] is answer["lift_rate_interval"] is None
    assert answer["perturbation"] is None and best["trial"] == 2  # "best" kept as it was


def test_the_robots_lift_test_of_the_answer_is_its_lifts(shared_server: Server) -> None:
    client = shared_server.client()
    client.create_study("lifted", n_init=2, iterations=0, optimizer="sobol", **BOX_STUDY)
    assert client.status("lifted")["answer"] is None
    client.tell("lifted", client.ask("lifted")["trial"], y=-0.5)
    told = client.tell("lifted", client.ask("lifted")["trial"], report=_quiet_report(
        {"success": True, "rise": 0.05, "slip": 0.001, "reason": None}))
    assert told["components"]["lift"] == {"success": True, "rise": 0.05, "slip": 0.001,
                                          "reason": None}
    answer = client.status("lifted")["answer"]
    assert (answer["trial"], answer["source"]) == (1, "best_y")
    assert (answer["lifts"], answer["attempts"]) == (1, 1)
    low, high = answer["lift_rate_interval"]
    assert 0.0 < low < 0.1 and high == 1.0


def test_the_status_command_shows_the_answer_first(shared_server: Server, study: str) -> None:
    options = ["--url", shared_server.url, "--token-file", str(shared_server.token_file)]
    runner = CliRunner()
    shown = runner.invoke(app, ["status", study, *options], env={"COLUMNS": "200"})
    assert shown.exit_code == 0, shown.output
    lines = [line for line in shown.stdout.splitlines() if line.strip("─━│┃ ")]
    assert "3 of 4 trials told" in lines[0]
    rows = [line for line in lines if "│" in line]
    assert "answer" in rows[0] and "trial #2 (best y; a study has no robustness check)" in rows[0]
    assert "y 0.9000" in rows[0]
    assert [row.split("│")[1].strip() for row in rows[1:5]] == ["position", "quaternion",
                                                                 "params", "best y"]
    assert "x=" in rows[3] and "roll=" in rows[3]
    as_json = runner.invoke(app, ["status", study, "--format", "json", *options])
    assert as_json.exit_code == 0, as_json.output
    assert json.loads(as_json.stdout)["answer"]["trial"] == 2
    missing = runner.invoke(app, ["status", "no-such-study", *options])
    assert missing.exit_code == 2 and missing.stderr.count("\n") == 1
    assert "no study named" in missing.stderr
