"""Interruptions as a user meets them: a resume with another budget, Ctrl-C, a killed process."""

from __future__ import annotations

import hashlib
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspbo.cli.interruptions import resume_arguments
from graspbo.store import ReadOnlyRunStore

FAST = ["--mode", "free", "--init", "3", "--robustness", "0"]


def graspbo(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "graspbo", *args], capture_output=True,
                          text=True, timeout=300)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def interruptible() -> None:
    """In the child before it starts: Ctrl-C's default action, as a terminal's foreground
    process has it (a shell starts a background job with SIGINT ignored, its children inherit
    that, and Python then installs no KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_resume_arguments_replace_the_name_by_the_resume():
    assert resume_arguments(["optimize", "lego", "--name", "a", "--seed", "2"], "a") == [
        "optimize", "lego", "--seed", "2", "--resume", "a"]
    assert resume_arguments(["optimize", "lego", "--resume=a"], "a") == [
        "optimize", "lego", "--resume", "a"]
    assert resume_arguments(["optimize", "lego"], "lego-free") == [
        "optimize", "lego", "--resume", "lego-free"]


@pytest.fixture(scope="module")
def finished_store(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("budget") / "runs.db"
    result = graspbo("optimize", "lego", *FAST, "--iterations", "1", "--store", str(path),
                     "--name", "boxR", "--no-lift", "-q")
    assert result.returncode == 0, result.stderr
    return path


@pytest.mark.slow
def test_another_budget_on_resume_is_refused_up_front_naming_extend_budget(finished_store):
    before = digest(finished_store)
    result = graspbo("optimize", "lego", *FAST, "--iterations", "3", "--store",
                     str(finished_store), "--resume", "boxR", "--no-lift")
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr  # no progress bar before it
    assert "budget of 1 iterations (now 3)" in lines[0] and "--extend-budget" in lines[0]
    assert result.stdout == ""
    assert digest(finished_store) == before
    shrink = graspbo("optimize", "lego", *FAST, "--iterations", "0", "--store",
                     str(finished_store), "--resume", "boxR", "--extend-budget", "--no-lift")
    assert shrink.returncode == 2 and "grow, not shrink" in shrink.stderr
    assert digest(finished_store) == before


@pytest.mark.slow
def test_extend_budget_grows_a_finished_run_and_stores_its_budget(finished_store, tmp_path):
    copy = tmp_path / "runs.db"
    copy.write_bytes(finished_store.read_bytes())
    result = graspbo("optimize", "lego", *FAST, "--iterations", "3", "--store", str(copy),
                     "--resume", "boxR", "--extend-budget", "--no-lift", "-q",
                     "--format", "json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["n_trials"] == 6
    with ReadOnlyRunStore(copy) as store:
        run = store.get_run("boxR")
        assert run.status == "finished" and run.config["iterations"] == 3
        assert [t.index for t in store.trials("boxR")] == list(range(6))
    again = graspbo("optimize", "lego", *FAST, "--store", str(copy), "--resume", "boxR",
                    "--no-lift", "-q", "--format", "json")  # the stored budget is the run's
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["n_trials"] == 6


def _trials(path: Path, run: str) -> int:
    try:
        with ReadOnlyRunStore(path) as store:
            return store.get_run(run).n_trials
    except Exception:  # the store or the run does not exist yet
        return 0


@pytest.mark.slow
def test_ctrl_c_says_what_is_stored_and_how_to_continue(tmp_path):
    store = tmp_path / "runs.db"
    args = ["optimize", "lego", *FAST, "--iterations", "30", "--store", str(store),
            "--name", "cut", "--no-lift"]
    process = subprocess.Popen([sys.executable, "-m", "graspbo", *args], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               cwd=tmp_path, preexec_fn=interruptible)
    deadline = time.monotonic() + 240
    while _trials(store, "cut") < 2 and time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    with ReadOnlyRunStore(store) as reader:
        assert reader.get_run("cut").state.label == "running"
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert out == ""
    last = err.strip().splitlines()[-1]
    assert last.startswith("graspbo: interrupted: ")
    stored = _trials(store, "cut")
    assert f"run 'cut' has {stored} trial(s) stored" in last
    assert "Traceback" not in err
    with ReadOnlyRunStore(store) as reader:
        run = reader.get_run("cut")
    assert run.status == "running" and run.state.label == "interrupted"
    command = shlex.split(last.split("continue it with: ")[1])
    assert command[0] == "graspbo" and command[-2:] == ["--resume", "cut"]
    assert "--name" not in command
    # the printed command continues the run to its budget
    resumed = subprocess.run([sys.executable, "-m", "graspbo", *command[1:], "-q"],
                             capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    with ReadOnlyRunStore(store) as reader:
        run = reader.get_run("cut")
    assert run.n_trials == 33 and run.state.label == "finished"


@pytest.mark.slow
def test_a_killed_run_shows_as_interrupted_not_running(tmp_path):
    store = tmp_path / "runs.db"
    process = subprocess.Popen(
        [sys.executable, "-m", "graspbo", "optimize", "lego", *FAST, "--iterations", "30",
         "--store", str(store), "--name", "dead", "--no-lift", "-q"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    while _trials(store, "dead") < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    listed = graspbo("runs", "list", "--store", str(store))
    assert listed.returncode == 0, listed.stderr
    row = next(line for line in listed.stdout.splitlines() if "dead" in line)
    assert "interrupted" in row and "running" not in row


def _family_trials(path: Path, name: str) -> int:
    try:
        with ReadOnlyRunStore(path) as store:
            return sum(run.n_trials for run in store.list_runs()
                       if run.name.startswith(f"{name}/"))
    except Exception:  # the store does not exist yet
        return 0


@pytest.mark.slow
def test_ctrl_c_of_a_campaign_says_how_to_go_on(tmp_path):
    store = tmp_path / "runs.db"
    args = ["campaign", "objects", "--init", "3", "--iterations", "30", "--objects",
            "chips_can", "--mode", "free", "--reps", "1", "--store", str(store)]
    process = subprocess.Popen([sys.executable, "-m", "graspbo", *args], text=True,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
                               preexec_fn=interruptible)
    deadline = time.monotonic() + 240
    while _family_trials(store, "objects-3+30-free") < 2 and time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    _out, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("graspbo: interrupted: run 'objects-3+30-free' has 1 optimization(s)")
    assert last.endswith(shlex.join(["graspbo", *args]))
    with ReadOnlyRunStore(store) as reader:
        states = {run.name: run.state.label for run in reader.list_runs()}
    assert set(states.values()) == {"interrupted"}, states


@pytest.mark.slow
def test_a_taken_name_is_refused_before_any_work(finished_store):
    before = digest(finished_store)
    result = graspbo("optimize", "lego", *FAST, "--store", str(finished_store),
                     "--name", "boxR")
    assert result.returncode == 2 and result.stdout == ""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines == [f"graspbo: error: run 'boxR' already exists in {finished_store}; choose "
                     "another --name, or --resume boxR to continue it"]
    assert digest(finished_store) == before


@pytest.mark.slow
def test_the_checks_bar_counts_the_grasps_it_lifts_and_runs_best_names_the_answer(tmp_path):
    result = graspbo("optimize", "ycb_mug", "--mode", "free", "--init", "4", "--iterations",
                     "2", "--robustness", "2", "--store", str(tmp_path / "runs.db"),
                     "--no-cross-check", "--format", "json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    candidates = summary["robustness"]["candidates"]
    assert f"2 lifts x {len(candidates)} grasps" in result.stderr  # not the 5 asked for
    assert len(candidates) < 5
    table = graspbo("runs", "best", summary["run"], "--store", str(tmp_path / "runs.db"))
    assert table.returncode == 0 and f"trial #{summary['answer']['trial']} " in table.stdout
