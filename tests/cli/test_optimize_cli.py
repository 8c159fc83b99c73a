"""The optimize command as a user runs it: bad input, JSON output, kill -9 and resume."""

import hashlib
import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

# Every test starts graspbo in subprocesses (seconds each).
pytestmark = pytest.mark.slow


def graspbo(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "graspbo", *args], capture_output=True,
                          text=True, timeout=300, **kwargs)


def digest(path: Path) -> str | None:
    return hashlib.sha256(path.read_bytes()).hexdigest() if path.exists() else None


@pytest.fixture
def existing_store(tmp_path):
    path = tmp_path / "runs.db"
    result = graspbo("optimize", "lego", "--mode", "free", "--init", "2", "--iterations", "0",
                     "--store", str(path), "--name", "first", "--no-lift", "-q")
    assert result.returncode == 0, result.stderr
    return path


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["no_such_object"], "no_such_object"),
        (["lego", "--weights", "0.5,0.6,0,0"], "sum"),
        (["lego", "--init", "-1"], "init"),
        (["lego", "--iterations", "-2"], "iterations"),
        (["lego", "--metric", "speed"], "metric"),
        (["lego", "--mode", "flying"], "mode"),
        (["lego", "--executions", "3"], "executions"),
        (["lego", "--executions", "40", "--init", "5"], "--init"),
        (["lego", "--executions", "40", "--robustness", "2"], "--robustness"),
        (["lego", "--executions", "40", "--no-lift"], "no-lift"),
    ],
)
def test_bad_input_is_one_line_exit_2_store_unchanged(existing_store, args, message):
    before = digest(existing_store)
    result = graspbo("optimize", *args, "--mode" if "--mode" not in args else "--seed",
                     "free" if "--mode" not in args else "0", "--store", str(existing_store))
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert message in lines[0]
    assert "Traceback" not in result.stderr
    assert digest(existing_store) == before


def test_an_execution_budget_is_spent_and_said(tmp_path):
    from graspbo.optimize.budget import split_executions

    split = split_executions(60)
    assert split.attempts > 0  # a budget large enough for a check
    result = graspbo("optimize", "lego", "--mode", "free", "--executions", "60",
                     "--no-cross-check", "--store", str(tmp_path / "runs.db"), "--format",
                     "json", "--workers", "1")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    made = summary["executions"]
    assert made["budget"] == 60
    assert made["total"] == made["trials"] + made["check_lifts"] + made["lift_test"] <= 60
    assert made["trials"] == summary["n_trials"] == split.trials
    candidates = summary["robustness"]["candidates"]  # the check was made (of what closed)
    assert len(candidates) <= split.candidates
    assert all(c["attempts"] == split.attempts for c in candidates)
    assert made["check_lifts"] == split.attempts * len(candidates)
    table = graspbo("runs", "show", summary["run"], "--store", str(tmp_path / "runs.db"))
    assert table.returncode == 0, table.stderr
    # resumed with a trial count, the run's own budget is named (not a flag the user left out)
    refused = graspbo("optimize", "lego", "--mode", "free", "--resume", summary["run"],
                      "--init", "5", "--store", str(tmp_path / "runs.db"))
    assert refused.returncode == 2
    lines = [line for line in refused.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "execution budget (60)" in lines[0] and "--init" in lines[0]


def test_unwritable_store_path(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = graspbo("optimize", "lego", "--mode", "free", "--store", str(blocker / "runs.db"))
    assert result.returncode == 2
    assert len([line for line in result.stderr.splitlines() if line.strip()]) == 1
    assert blocker.read_text() == "not a directory"


def test_corrupt_store_is_refused_and_untouched(tmp_path):
    path = tmp_path / "runs.db"
    path.write_bytes(b"this is not sqlite" * 100)
    before = digest(path)
    result = graspbo("optimize", "lego", "--mode", "free", "--store", str(path))
    assert result.returncode == 2
    assert digest(path) == before


def test_json_output_is_one_object(tmp_path):
    result = graspbo("optimize", "lego", "--mode", "free", "--init", "3", "--iterations", "1",
                     "--store", str(tmp_path / "runs.db"), "--format", "json", "--no-lift")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["n_trials"] == 4
    for key in ("best_y", "best_components", "best_pose", "lift_success",
                "first_trial_above_0_5", "wall_time_s", "files"):
        assert key in summary
    for path in summary["files"].values():
        assert Path(path).stat().st_size > 0


def test_an_object_out_of_the_arms_reach_is_said(tmp_path):
    # the Lego put at a corner of the table, where the capability map has no pose for it
    result = graspbo("optimize", "lego", "--object-pose", "0.35,0.35,0", "--init", "2",
                     "--iterations", "2", "--store", str(tmp_path / "runs.db"),
                     "--format", "json", "--no-lift")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    infeasible = summary["infeasible_trials"]
    assert sum(infeasible.values()) >= 2
    assert set(infeasible) <= {"outside_capability_map", "no_ik", "workbench_collision",
                               "self_collision", "arm_collision", "approach_collision"}
    assert "poses the arm cannot reach" in result.stderr
    assert "--object-pose" in result.stderr


def _stored_indices(path: Path, run: str) -> list[int]:
    """The stored trial indices of ``run``; none while the store file or its schema is not there
    yet (the writer creates the file, then its tables in one transaction)."""
    if not path.exists():
        return []
    with sqlite3.connect(path) as db:
        listed = db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")
        tables = {row[0] for row in listed}
        if not {"runs", "trials"} <= tables:
            return []
        rows = db.execute("SELECT idx FROM trials JOIN runs ON runs.id = trials.run_id "
                          "WHERE runs.name = ? ORDER BY idx", (run,)).fetchall()
    return [row[0] for row in rows]


def test_killed_run_resumes_to_exact_count(tmp_path):
    store = tmp_path / "runs.db"
    args = ["optimize", "lego", "--mode", "free", "--init", "4", "--iterations", "6",
            "--store", str(store), "--resume", "crash", "--no-lift", "-q"]
    process = subprocess.Popen([sys.executable, "-m", "graspbo", *args],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while len(_stored_indices(store, "crash")) < 5 and time.monotonic() < deadline:
        if process.poll() is not None:
            break
        time.sleep(0.05)
    assert process.poll() is None, "the run finished before it could be killed"
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    stored_before = _stored_indices(store, "crash")
    assert 5 <= len(stored_before) < 10
    result = graspbo(*args)
    assert result.returncode == 0, result.stderr
    indices = _stored_indices(store, "crash")
    assert indices == list(range(10))
    assert indices[: len(stored_before)] == stored_before
