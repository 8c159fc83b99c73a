"""A run's robustness check on its page: candidates, lifts of K attempts, answer, perturbation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient
from made_runs import CHECKED_RUN, SCRIPT, SIM_RUN, write_checked_run
from scipy.stats import beta

from graspbo.dashboard import create_app
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunStore, TrialRecord


def _check(store: Path, run: str) -> dict | None:
    reply = TestClient(create_app(store)).get("/api/run", params={"name": run})
    assert reply.status_code == 200
    return reply.json()["robustness"]


def test_candidates_lifts_and_the_answer_of_the_stored_check(made_store: Path,
                                                             tmp_path: Path) -> None:
    check = _check(made_store, CHECKED_RUN)
    assert check is not None
    report = write_checked_run(tmp_path / "runs.db", CHECKED_RUN)  # the same check again
    assert [c["trial"] for c in check["candidates"]] == [c.trial for c in report.candidates]
    assert [c["lifts"] for c in check["candidates"]] == [sum(s) for s in SCRIPT] == [2, 4, 0]
    assert all(c["tried"] == 5 for c in check["candidates"])
    for candidate in check["candidates"]:  # Clopper-Pearson from the beta quantiles
        k = candidate["lifts"]
        low = beta.ppf(0.025, k, 6 - k) if k > 0 else 0.0
        high = beta.ppf(0.975, k + 1, 5 - k) if k < 5 else 1.0
        np.testing.assert_allclose(candidate["rate_interval"], [low, high], atol=1e-9)
    first = check["candidates"][0]["attempts"]
    assert [a["attempt"] for a in first] == [1, 2, 3, 4, 5]
    assert [a["success"] for a in first] == list(SCRIPT[0])
    assert [a["reason"] for a in first] == [None, "dropped", None, "dropped", "dropped"]
    assert first[0]["rise"] == 0.1 and first[1]["slip"] == 0.002
    assert report.answer is not None
    assert check["answer"] == report.answer.trial == check["candidates"][1]["trial"]
    assert check["summary"] == report.summary()
    assert check["attempts"] == 5 and check["status"] == "finished"
    assert check["perturbation"] == report.perturbation


def test_each_candidate_says_whether_its_hand_starts_clear_of_the_object(
        made_store: Path, tmp_path: Path) -> None:
    assert all(c["colliding_links"] == 0 for c in _check(made_store, CHECKED_RUN)["candidates"])
    store = tmp_path / "runs.db"
    report = write_checked_run(store, "inside", n_j=2)  # every trial starts in the object
    check = _check(store, "inside")
    assert check is not None
    assert [c["colliding_links"] for c in check["candidates"]] == [2, 2, 2]
    assert check["summary"] == report.summary()
    assert check["summary"].endswith("; starts with 2 hand links in the object")


def test_without_a_summary_the_lifts_show_and_the_answer_is_unknown(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    write_checked_run(store, "bare", summary=False)
    check = _check(store, "bare")
    assert check is not None
    assert [c["lifts"] for c in check["candidates"]] == [2, 4, 0]
    assert check["answer"] is None and check["summary"] is None


def test_a_check_in_progress_has_no_interval_for_a_candidate_not_lifted_yet(
        tmp_path: Path) -> None:
    store_path = tmp_path / "runs.db"
    with RunStore(store_path) as store:
        store.create_run("p", {"kind": "optimize"}, 0)
        store.finish_run("p")  # the check runs after its run finished
        child = f"p/{ROBUSTNESS_RUN}"
        store.create_run(child, {"kind": ROBUSTNESS_RUN, "run": "p", "candidates": [3, 5],
                                 "attempts": 5, "perturbation": "repeated execution"}, 0)
        store.append_trial(child, TrialRecord(
            index=0, phase="init", x=(0.0,), y=1.0, failure=None, timings={},
            components={"trial": 3, "attempt": 1, "success": True, "rise": 0.1, "slip": 0.0}))
    check = _check(store_path, "p")
    assert check is not None and check["status"] == "running"
    first, second = check["candidates"]
    assert (first["lifts"], first["tried"]) == (1, 1)
    np.testing.assert_allclose(first["rate_interval"], [0.025, 1.0], atol=1e-12)  # 1 of 1
    assert (second["tried"], second["rate_interval"]) == (0, None)


def test_each_candidate_says_at_how_many_placements_it_is_reached(made_store: Path,
                                                                  tmp_path: Path) -> None:
    store_path = tmp_path / "runs.db"
    with RunStore(store_path) as store:
        store.create_run("p", {"kind": "optimize"}, 0)
        store.finish_run("p")
        store.create_run(f"p/{ROBUSTNESS_RUN}", {
            "kind": ROBUSTNESS_RUN, "run": "p", "candidates": [3, 5], "attempts": 5,
            "perturbation": "p", "reach": {"3": 31, "5": 40}, "reach_draws": 40}, 0)
    check = _check(store_path, "p")
    assert check is not None and check["reach_draws"] == 40
    assert [(c["trial"], c["reached"]) for c in check["candidates"]] == [(3, 31), (5, 40)]
    repeats = _check(made_store, CHECKED_RUN)  # a robot's plain repeats: no placements
    assert repeats is not None and repeats["reach_draws"] is None
    assert all(c["reached"] is None for c in repeats["candidates"])


def test_a_run_without_a_check_has_none(made_store: Path) -> None:
    assert _check(made_store, SIM_RUN) is None


def test_a_checks_lifts_in_the_other_engine_are_shown_apart(tmp_path: Path) -> None:
    store_path = tmp_path / "runs.db"
    with RunStore(store_path) as store:
        store.create_run("p", {"kind": "optimize"}, 0)
        store.finish_run("p")
        child = f"p/{ROBUSTNESS_RUN}"
        store.create_run(child, {"kind": ROBUSTNESS_RUN, "run": "p", "candidates": [3],
                                 "attempts": 2, "perturbation": "p", "other_engine": "mujoco",
                                 "other_world": "free hand, perturbed world"}, 0)
        for index, (attempt, held, engine) in enumerate(
                [(1, True, None), (2, True, None), (1, False, "mujoco"), (2, True, "mujoco")]):
            components = {"trial": 3, "attempt": attempt, "success": held}
            if engine:
                components["engine"] = engine
            store.append_trial(child, TrialRecord(index=index, phase="init", x=(0.0,),
                                                  y=float(held), components=components))
    check = _check(store_path, "p")
    assert check is not None and check["other_engine"] == "mujoco"
    assert check["other_world"] == "free hand, perturbed world"
    (candidate,) = check["candidates"]
    assert (candidate["lifts"], candidate["tried"]) == (2, 2)
    other = candidate["other"]
    assert (other["lifts"], other["tried"]) == (1, 2)
    assert [a["success"] for a in other["attempts"]] == [False, True]
    np.testing.assert_allclose(other["rate_interval"],
                               [beta.ppf(0.025, 1, 2), beta.ppf(0.975, 2, 1)], atol=1e-9)
