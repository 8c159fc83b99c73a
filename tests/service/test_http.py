"""The HTTP API on a real server: authentication, validation that writes nothing, conflicts,
and the ``graspbo ask`` / ``graspbo tell`` commands."""

from __future__ import annotations

import json
import math

import httpx
import numpy as np
import pytest
from service_harness import BOX_STUDY, Server, store_snapshot
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.robot import ServiceCallError


def _report(n_fingers: int = 3, shape: tuple[int, int, int] = (4, 4, 3)) -> dict:
    """A report of an all-quiet hand: valid readings, no contact."""
    tip = {"taxels": np.zeros(shape).tolist(), "position": [0.0, 0.0, 0.1],
           "orientation": [0.0, 0.0, 0.0, 1.0]}
    return {"fingertips": [tip] * n_fingers, "joint_angles": [0.1] * 6}


@pytest.fixture(scope="module")
def study(shared_server: Server) -> str:
    client = shared_server.client()
    client.create_study("box", n_init=2, iterations=2, hyperparameters="map", **BOX_STUDY)
    return "box"


def test_health_is_open_and_everything_else_needs_the_token(shared_server: Server,
                                                             study: str) -> None:
    url = shared_server.url
    assert httpx.get(f"{url}/health").json()["status"] == "ok"
    wrong = {"Authorization": "Bearer " + "x" * 43}
    for method, path in (("GET", "/studies"), ("GET", f"/studies/{study}"),
                         ("POST", f"/studies/{study}/ask"), ("POST", f"/studies/{study}/tell"),
                         ("GET", "/openapi.json"), ("GET", "/no/such/path")):
        for headers in ({}, wrong, {"Authorization": shared_server.token},  # scheme missing
                        {"Authorization": f"Basic {shared_server.token}"}):
            response = httpx.request(method, url + path, headers=headers, json={})
            assert response.status_code == 401, (method, path, headers)
            assert response.headers["www-authenticate"].startswith("Bearer")
    good = {"Authorization": f"Bearer {shared_server.token}"}
    assert httpx.get(f"{url}/studies", headers=good).json()["studies"] == [study]
    spec = httpx.get(f"{url}/openapi.json", headers=good).json()
    assert spec["components"]["securitySchemes"]["bearer"]["scheme"] == "bearer"
    assert spec["paths"]["/health"]["get"]["security"] == []


def test_unauthenticated_requests_never_reach_the_store(shared_server: Server, study: str) -> None:
    before = store_snapshot(shared_server.store)
    response = httpx.post(f"{shared_server.url}/studies/{study}/ask")
    assert response.status_code == 401
    response = httpx.post(f"{shared_server.url}/studies", json={"name": "intruder", **BOX_STUDY})
    assert response.status_code == 401
    assert store_snapshot(shared_server.store) == before


@pytest.mark.parametrize(("body", "field"), [
    ('{"trial": 0, "y": NaN}', "y"),
    ('{"trial": 0, "y": Infinity}', "y"),
    ('{"trial": 0, "y": 0.5, "unknown": 1}', "unknown"),
    ('{"trial": -1, "y": 0.5}', "trial"),
    ('{"trial": 0}', "body"),
    ('{"trial": 0, "y": 0.5, "x": [0, 0, 0, 0]}', "body"),
    ('{"trial": 0, "y": "high"}', "y"),
    ('{"trial": 0, "y": true}', "y"),
    ('{"trial": 0, "y": 1e9}', "y"),
    ('{"trial": 0, "report": {"fingertips": [{"taxels": [[[0, 0, NaN]]], '
     '"position": [0, 0, 0], "orientation": [0, 0, 0, 1]}]}}', "taxels"),
    ('{"trial": 0, "report": {"fingertips": [], "joint_angles": [0.1, NaN]}}', "joint_angles"),
    ('{"trial": 0, "report": {"fingertips": [], "failure": "exploded"}}', "failure"),
    ('{"trial": 0, "y": 0.5', "body"),  # truncated JSON
    ("not json at all", "body"),
])
def test_malformed_tell_bodies_get_422_naming_the_field(shared_server: Server, study: str,
                                                        body: str, field: str) -> None:
    client = shared_server.client()
    client.ask(study, reissue=True) if client.pending(study) else client.ask(study)
    before = store_snapshot(shared_server.store)
    response = httpx.post(f"{shared_server.url}/studies/{study}/tell", content=body,
                          headers={"Authorization": f"Bearer {shared_server.token}",
                                   "Content-Type": "application/json"})
    assert response.status_code == 422, response.text
    locations = [".".join(str(p) for p in item["loc"]) for item in response.json()["detail"]]
    assert any(field in location for location in locations), locations
    assert store_snapshot(shared_server.store) == before


@pytest.mark.parametrize(("report", "location"), [
    (_report(shape=(4, 3, 3)), ["body", "report", "fingertips", 0, "taxels"]),
    (_report(shape=(5, 4, 3)), ["body", "report", "fingertips", 0, "taxels"]),
    (_report(n_fingers=2), ["body", "report", "fingertips"]),
    ({**_report(), "fingertips": [{**_report()["fingertips"][0],
                                   "orientation": [0.0, 0.0, 0.0, 2.0]}] * 3},
     ["body", "report", "fingertips", 0]),
    ({**_report(), "fingertips": [{**_report()["fingertips"][0],
                                   "jacobian": [[0.0] * 5] * 6}] * 3},
     ["body", "report"]),
])
def test_reports_that_do_not_fit_the_hand_are_refused(shared_server: Server, study: str,
                                                      report: dict, location: list) -> None:
    client = shared_server.client()
    asked = client.ask(study, reissue=True) if client.pending(study) else client.ask(study)
    before = store_snapshot(shared_server.store)
    response = httpx.post(f"{shared_server.url}/studies/{study}/tell",
                          json={"trial": asked["trial"], "report": report},
                          headers={"Authorization": f"Bearer {shared_server.token}"})
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert [item["loc"] for item in detail] == [location]
    assert store_snapshot(shared_server.store) == before


def test_a_point_outside_the_space_is_refused_naming_its_coordinate(
    shared_server: Server,
) -> None:
    server = shared_server
    client = server.client()
    created = client.create_study("own", n_init=2, iterations=0, **BOX_STUDY)
    upper_z = BOX_STUDY["bounds"]["upper"][2] + created["config"]["finger_length"]
    before = store_snapshot(server.store)
    with pytest.raises(ServiceCallError) as error:
        client.tell("own", x=[0.0, 0.0, upper_z + 0.01, 0.0], y=0.2)
    assert error.value.status == 422
    assert "body.x.2" in error.value.message and "z" in error.value.message
    with pytest.raises(ServiceCallError) as error:
        client.tell("own", x=[0.0, 0.0, 0.0], y=0.2)
    assert error.value.status == 422 and "body.x" in error.value.message
    assert store_snapshot(server.store) == before
    told = client.tell("own", x=[0.01, 0.0, upper_z, math.pi], y=0.2)
    assert told["trial"] == 0 and told["n_told"] == 1
    assert client.trials("own")[0]["x"] == [0.01, 0.0, upper_z, math.pi]


def test_bodies_over_the_limit_get_413_and_write_nothing(shared_server: Server) -> None:
    server = shared_server
    client = server.client()
    client.create_study("big", n_init=2, iterations=0, **BOX_STUDY)
    asked = client.ask("big")
    before = store_snapshot(server.store)
    headers = {"Authorization": f"Bearer {server.token}", "Content-Type": "application/json"}
    # Valid JSON, padded past the server's default limit of 256 KiB.
    big = json.dumps({"trial": asked["trial"], "report": _report()}) + " " * 300_000
    response = httpx.post(f"{server.url}/studies/big/tell", content=big, headers=headers)
    assert response.status_code == 413
    # Without a declared length the limit applies to the bytes received.
    chunks = (big[i:i + 1000].encode() for i in range(0, len(big), 1000))
    response = httpx.post(f"{server.url}/studies/big/tell", content=chunks, headers=headers)
    assert response.status_code == 413
    assert store_snapshot(server.store) == before
    assert client.tell("big", asked["trial"], y=0.3)["n_told"] == 1


def test_conflicts_get_409_with_a_clear_message(shared_server: Server) -> None:
    server = shared_server
    client = server.client()
    client.create_study("seq", n_init=1, iterations=0, **BOX_STUDY)
    asked = client.ask("seq")
    with pytest.raises(ServiceCallError) as error:
        client.ask("seq")
    assert error.value.status == 409 and "pending" in error.value.message
    with pytest.raises(ServiceCallError) as error:
        client.tell("seq", asked["trial"] + 1, y=0.1)
    assert error.value.status == 404
    client.tell("seq", asked["trial"], y=0.4)
    with pytest.raises(ServiceCallError) as error:
        client.tell("seq", asked["trial"], y=0.9)
    assert error.value.status == 409 and "already told" in error.value.message
    with pytest.raises(ServiceCallError) as error:
        client.ask("seq")
    assert error.value.status == 409 and "complete" in error.value.message
    assert [t["y"] for t in client.trials("seq")] == [0.4]
    assert client.status("seq")["status"] == "finished"
    with pytest.raises(ServiceCallError) as error:
        client.create_study("seq", n_init=2, iterations=0, **BOX_STUDY)
    assert error.value.status == 409 and "other settings: n_init 1 (now 2);" in error.value.message
    assert client.create_study("seq", n_init=1, iterations=0, **BOX_STUDY)["n_told"] == 1


def test_ask_and_tell_commands_speak_json(shared_server: Server, tmp_path) -> None:
    server = shared_server
    server.client().create_study("shell", n_init=1, iterations=0, **BOX_STUDY)
    options = ["--url", server.url, "--token-file", str(server.token_file)]
    runner = CliRunner()
    asked = runner.invoke(app, ["ask", "shell", *options])
    assert asked.exit_code == 0, asked.output
    trial = json.loads(asked.stdout)
    assert trial["trial"] == 0 and len(trial["pose"]["world"]["position"]) == 3
    report_file = tmp_path / "report.json"
    report_file.write_text(json.dumps(_report()))
    told = runner.invoke(app, ["tell", "shell", "0", "--report", str(report_file), *options])
    assert told.exit_code == 0, told.output
    reply = json.loads(told.stdout)
    assert reply["complete"] and reply["components"]["n_c"] == 0
    again = runner.invoke(app, ["tell", "shell", "0", "--y", "0.5", *options])
    assert again.exit_code == 2
    assert again.stderr.count("\n") == 1 and "already told" in again.stderr
    bad_token = tmp_path / "bad.txt"
    bad_token.write_text("y" * 40)
    denied = runner.invoke(app, ["ask", "shell", "--url", server.url, "--token-file",
                                 str(bad_token)])
    assert denied.exit_code == 2 and "401" in denied.stderr


def test_a_study_of_a_catalogue_object_is_measured_by_the_simulator(shared_server: Server
                                                                    ) -> None:
    client = shared_server.client()
    created = client.create_study("mug-study", object="mug", n_init=1, iterations=0)
    config = created["config"]
    lower, upper, center = (np.array(config[k]) for k in ("bounds_lower", "bounds_upper",
                                                          "center"))
    assert config["object"] == "mug"
    assert np.all(lower < upper) and lower[2] >= -1e-3  # resting on the table top
    assert np.all(lower <= center) and np.all(center <= upper)
    before = store_snapshot(shared_server.store)
    for name in ("no_such_object", "/etc/passwd"):
        with pytest.raises(ServiceCallError) as error:
            client.create_study("other", object=name)
        assert error.value.status == 422 and "body.object" in error.value.message
    with pytest.raises(ServiceCallError) as error:
        client.create_study("other", object="mug", **BOX_STUDY)
    assert error.value.status == 422 and "not both" in error.value.message
    assert store_snapshot(shared_server.store) == before
