"""Issue 32, defect 2: a study created again with another budget is decided up front: refused
with a 409 naming the stored and the given budget and ``extend_budget``, or, with it, the new
budget is stored and the study continues to it; a budget below the trials told is refused."""

from __future__ import annotations

from dataclasses import replace

import pytest
from service_harness import BOX, BOX_STUDY, Server, store_snapshot

from graspbo.robot import ServiceCallError
from graspbo.service import StudyConfig, StudyConflictError, StudyService
from graspbo.store import RunStore

_SETTINGS = {"n_init": 1, "optimizer": "sobol", **BOX_STUDY}


def _conflict(client, name: str, **settings) -> str:
    with pytest.raises(ServiceCallError) as error:
        client.create_study(name, **{**_SETTINGS, **settings})
    assert error.value.status == 409
    return error.value.message


def test_another_budget_is_refused_unless_extended_then_stored_and_continued(
    shared_server: Server,
) -> None:
    client = shared_server.client()
    client.create_study("grow", iterations=0, **_SETTINGS)
    client.tell("grow", client.ask("grow")["trial"], y=0.2)
    assert client.status("grow")["status"] == "finished"
    before = store_snapshot(shared_server.store)
    message = _conflict(client, "grow", iterations=1)
    assert "iterations 0 (now 1)" in message and "extend_budget: true" in message
    assert "\n" not in message
    assert store_snapshot(shared_server.store) == before
    extended = client.create_study("grow", iterations=1, extend_budget=True, **_SETTINGS)
    assert (extended["status"], extended["n_trials"], extended["complete"]) == ("running", 2,
                                                                                False)
    assert extended["config"]["iterations"] == 1 and "extend_budget" not in extended["config"]
    with RunStore(shared_server.store) as store:
        assert store.get_run("grow").config["iterations"] == 1
    asked = client.ask("grow")
    assert asked["trial"] == 1 and asked["n_trials"] == 2
    told = client.tell("grow", asked["trial"], y=0.4)
    assert told["complete"] and client.status("grow")["status"] == "finished"
    # The same budget again is the existing study, with or without the option.
    assert client.create_study("grow", iterations=1, **_SETTINGS)["n_told"] == 2
    assert client.create_study("grow", iterations=1, extend_budget=True,
                               **_SETTINGS)["n_told"] == 2


def test_a_budget_below_the_trials_told_is_refused_even_when_extending(
    shared_server: Server,
) -> None:
    client = shared_server.client()
    client.create_study("shrink", iterations=3, **_SETTINGS)
    for _ in range(2):
        client.tell("shrink", client.ask("shrink")["trial"], y=0.1)
    client.ask("shrink")
    before = store_snapshot(shared_server.store)
    message = _conflict(client, "shrink", iterations=1, extend_budget=True)
    assert "2 trials told and 1 pending" in message and "2 trials (iterations 1)" in message
    message = _conflict(client, "shrink", iterations=5, n_init=2, extend_budget=True)
    assert "other settings: n_init 1 (now 2), iterations 3 (now 5)" in message
    assert store_snapshot(shared_server.store) == before
    # Down to the trials told and pending: stored, and the pending trial is the last one.
    smaller = client.create_study("shrink", iterations=2, extend_budget=True, **_SETTINGS)
    assert smaller["n_trials"] == 3 and not smaller["complete"]
    assert client.tell("shrink", 2, y=0.3)["complete"]
    assert client.status("shrink")["status"] == "finished"


def test_a_budget_stored_by_another_process_is_followed(tmp_path) -> None:
    config = StudyConfig(**BOX, n_init=1, iterations=0, optimizer="sobol")
    serving = StudyService(tmp_path / "s.db")
    serving.create("t", config)
    serving.tell("t", trial=serving.ask("t")["trial"], y=0.5)
    with pytest.raises(StudyConflictError, match="complete"):
        serving.ask("t")
    StudyService(tmp_path / "s.db").create("t", replace(config, iterations=2),
                                           extend_budget=True)
    asked = serving.ask("t")
    assert (asked["trial"], asked["n_trials"]) == (1, 3)
    assert serving.status("t")["config"]["iterations"] == 2
