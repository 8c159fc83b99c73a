"""Several pending trials per study (``max_pending``): robots or simulators sharing a study get
distinct trials at distinct points, each handed out once, told in any order."""

from __future__ import annotations

import threading
from itertools import combinations

import numpy as np
import pytest
from service_harness import BOX, BOX_STUDY, Clock, Server, box_y

from graspbo.robot import Client, ServiceCallError
from graspbo.service import StudyConfig, StudyConflictError, StudyService
from graspbo.store import RunStore


def _distinct(points: list[list[float]]) -> bool:
    return all(np.linalg.norm(np.subtract(a, b)) > 1e-6 for a, b in combinations(points, 2))


def test_four_concurrent_clients_get_four_pending_trials_all_told_none_twice(start) -> None:
    server: Server = start()
    setup = server.client()
    setup.create_study("shared", **BOX_STUDY, n_init=2, iterations=6, hyperparameters="map",
                       seed=5, max_pending=4)
    n_clients, rounds = 4, 2
    barrier = threading.Barrier(n_clients, timeout=120)
    handed: list[dict] = []
    told: list[dict] = []
    seen_pending: list[list[int]] = []
    refused: list[int] = []
    errors: list[BaseException] = []
    lock = threading.Lock()

    def robot() -> None:
        try:
            with Client(server.url, token=server.token) as client:
                for _ in range(rounds):
                    trial = client.ask("shared")
                    with lock:
                        handed.append(trial)
                    if barrier.wait() == 0:  # every client holds a trial: one looks
                        seen_pending.append([p["trial"] for p in client.pending("shared")])
                        try:
                            client.ask("shared")
                        except ServiceCallError as error:
                            refused.append(error.status)
                    barrier.wait()
                    reply = client.tell("shared", trial["trial"], y=box_y(trial["x"]))
                    with lock:
                        told.append(reply)
                    barrier.wait()
        except BaseException as error:  # reported by the main thread
            errors.append(error)
            barrier.abort()

    threads = [threading.Thread(target=robot) for _ in range(n_clients)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    assert not errors, errors

    n_trials = n_clients * rounds
    indices = [trial["trial"] for trial in handed]
    assert sorted(indices) == list(range(n_trials))  # 8 distinct trials, none handed twice
    assert not any(trial["reissued"] for trial in handed)
    assert all(trial["attempts"] == 1 for trial in handed)
    assert [sorted(p) for p in seen_pending] == [[0, 1, 2, 3], [4, 5, 6, 7]]
    assert refused == [409, 409]
    # Distinct points and poses, the model's ones too (round 2 is all BO, with up to 3 pending).
    assert [t["phase"] for t in sorted(handed, key=lambda t: t["trial"])] == ["init"] * 2 + [
        "bo"] * 6
    assert _distinct([trial["x"] for trial in handed])
    assert _distinct([trial["pose"]["world"]["position"] + trial["pose"]["world"]["orientation"]
                      for trial in handed])
    assert sorted(reply["trial"] for reply in told) == list(range(n_trials))
    assert sum(reply["complete"] for reply in told) == 1
    status = setup.status("shared")
    assert (status["n_told"], status["complete"], status["pending"]) == (n_trials, True, [])
    server.stop()
    with RunStore(server.store) as store:
        assert store.get_run("shared").status == "finished"
        assert store.pending("shared") == []
        stored = {t.index: list(t.x) for t in store.trials("shared")}
    assert stored == {trial["trial"]: trial["x"] for trial in handed}


def test_a_proposal_fantasizes_the_pending_points(tmp_path) -> None:
    config = dict(BOX, n_init=2, iterations=4, hyperparameters="map", seed=2)
    batch = StudyService(tmp_path / "batch.db")
    batch.create("s", StudyConfig(**config, max_pending=3))
    single = StudyService(tmp_path / "single.db")
    single.create("s", StudyConfig(**config))
    for service in (batch, single):
        for _ in range(2):
            trial = service.ask("s")
            service.tell("s", trial=trial["trial"], y=box_y(trial["x"]))
    asked = [batch.ask("s") for _ in range(3)]
    assert [t["trial"] for t in asked] == [2, 3, 4]
    assert [t["phase"] for t in asked] == ["bo"] * 3
    # The first is the model's proposal without pending points, as a one-at-a-time study's;
    # the others avoid it (the engine's ask alone would return that same point three times).
    np.testing.assert_allclose(asked[0]["x"], single.ask("s")["x"], rtol=0, atol=1e-12)
    assert _distinct([t["x"] for t in asked])


def test_pending_trials_are_limited_and_reissued_oldest_first(tmp_path) -> None:
    clock = Clock()
    service = StudyService(tmp_path / "s.db", clock=clock)
    service.create("s", StudyConfig(**BOX, n_init=4, iterations=0, max_pending=2,
                                    pending_timeout=60.0))
    assert service.ask("s")["trial"] == 0
    clock.now += 10.0
    assert service.ask("s")["trial"] == 1
    with pytest.raises(StudyConflictError, match=r"trial 0 .*2 pending, at most 2"):
        service.ask("s")
    clock.now += 5.0
    again = service.ask("s", reissue=True)  # the one handed out longest ago
    assert (again["trial"], again["reissued"], again["attempts"]) == (0, True, 2)
    clock.now += 54.0
    with pytest.raises(StudyConflictError, match="trial 1 "):
        service.ask("s")
    clock.now += 1.0  # trial 1 was handed out 60 s ago, trial 0 55 s ago
    again = service.ask("s")
    assert (again["trial"], again["reissued"], again["attempts"]) == (1, True, 2)
    # Told in any order; each freed place goes to a new trial, until the budget is handed out.
    service.tell("s", trial=1, y=0.5)
    assert service.ask("s")["trial"] == 2
    service.tell("s", trial=0, y=0.25)
    assert service.ask("s")["trial"] == 3
    with pytest.raises(StudyConflictError, match="the last 2 trial"):
        service.ask("s")
    assert [t["trial"] for t in service.trials("s")] == [0, 1]


def test_a_study_told_out_of_order_proposes_what_one_told_in_order_would(tmp_path) -> None:
    config = StudyConfig(**BOX, n_init=2, iterations=4, hyperparameters="map", seed=4,
                         max_pending=2)
    service = StudyService(tmp_path / "s.db")
    service.create("s", config)
    asked = [service.ask("s"), service.ask("s")]
    for trial in reversed(asked):
        service.tell("s", trial=trial["trial"], y=box_y(trial["x"]))
    asked.append(service.ask("s"))
    service.tell("s", trial=2, y=box_y(asked[2]["x"]))
    asked += [service.ask("s"), service.ask("s")]
    service.tell("s", trial=4, y=box_y(asked[4]["x"]))  # before trial 3
    asked.append(service.ask("s"))
    # The same states reached by tells in index order give the same proposals: the optimizer
    # is told the trials in index order whatever order they came in.
    replay = StudyService(tmp_path / "replay.db")
    replay.create("s", config)
    for trial in asked:
        np.testing.assert_allclose(replay.ask("s")["x"], trial["x"], rtol=0, atol=1e-12)
        if trial["trial"] not in (3, 5):
            replay.tell("s", trial=trial["trial"], y=box_y(trial["x"]))
