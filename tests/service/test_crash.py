"""A server killed with SIGKILL in the middle of a study loses nothing when restarted, and two
clients drive two studies at the same time."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from service_harness import BOX_STUDY, Server


def _objective(x: list[float]) -> float:
    """A smooth test objective of the pose parameters with its maximum inside the box."""
    point = np.asarray(x)
    return float(np.exp(-np.sum((point[:3] - np.array([0.02, -0.01, 0.08])) ** 2) / 0.01)
                 * (1.0 + 0.1 * np.cos(point[3])))


@pytest.mark.slow
def test_sigkill_mid_study_loses_no_told_trial_and_reissues_the_pending_one(start) -> None:
    server: Server = start()
    client = server.client()
    client.create_study("crash", n_init=3, iterations=3, hyperparameters="map", seed=7,
                        **BOX_STUDY)
    told = []
    for _ in range(4):
        trial = client.ask("crash")
        told.append(client.tell("crash", trial["trial"], y=_objective(trial["x"])))
    pending = client.ask("crash")
    assert pending["trial"] == 4
    server.kill()

    restarted = start()
    client = restarted.client()
    status = client.status("crash")
    assert status["n_told"] == 4
    assert [p["trial"] for p in status["pending"]] == [4]
    stored = client.trials("crash")
    assert [t["trial"] for t in stored] == [0, 1, 2, 3]
    assert [t["y"] for t in stored] == [t["y"] for t in told]
    again = client.ask("crash", reissue=True)
    assert again["trial"] == 4 and again["reissued"] and again["attempts"] == 2
    assert again["x"] == pending["x"] and again["pose"] == pending["pose"]
    while True:
        reply = client.tell("crash", again["trial"], y=_objective(again["x"]))
        if reply["complete"]:
            break
        again = client.ask("crash")
    trials = client.trials("crash")
    assert [t["trial"] for t in trials] == list(range(6))
    assert client.status("crash")["status"] == "finished"


@pytest.mark.slow
def test_two_clients_on_two_studies_at_once_both_complete(start) -> None:
    server = start()
    results: dict[str, list[float]] = {}
    errors: list[BaseException] = []

    def drive(name: str, seed: int) -> None:
        try:
            client = server.client()
            client.create_study(name, n_init=3, iterations=3, hyperparameters="map", seed=seed,
                                **BOX_STUDY)
            ys = []
            while True:
                trial = client.ask(name)
                reply = client.tell(name, trial["trial"], y=_objective(trial["x"]))
                ys.append(reply["y"])
                if reply["complete"]:
                    break
            results[name] = ys
        except BaseException as error:  # reported below, in the test's thread
            errors.append(error)

    threads = [threading.Thread(target=drive, args=(f"robot{i}", i)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert not errors, errors
    assert sorted(results) == ["robot0", "robot1"]
    client = server.client()
    for name, ys in results.items():
        stored = client.trials(name)
        assert [t["y"] for t in stored] == ys and len(ys) == 6
        assert client.status(name)["status"] == "finished"
    # Different seeds: the studies explored different points.
    assert client.trials("robot0")[0]["x"] != client.trials("robot1")[0]["x"]
