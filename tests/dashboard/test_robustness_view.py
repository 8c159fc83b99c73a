"""A run's robustness check on its page: candidates, lifts of K attempts, answer, perturbation."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient
from made_runs import CHECKED_RUN, SCRIPT, SIM_RUN, write_checked_run

from graspbo.dashboard import create_app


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


def test_without_a_summary_the_lifts_show_and_the_answer_is_unknown(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    write_checked_run(store, "bare", summary=False)
    check = _check(store, "bare")
    assert check is not None
    assert [c["lifts"] for c in check["candidates"]] == [2, 4, 0]
    assert check["answer"] is None and check["summary"] is None


def test_a_run_without_a_check_has_none(made_store: Path) -> None:
    assert _check(made_store, SIM_RUN) is None
