"""Several processes on one store, and a writer killed with SIGKILL in the middle of a run or of
one transaction."""

from __future__ import annotations

import multiprocessing
import os
import queue
import signal

import pytest
from store_helpers import append_killed_at, append_trials, ensure_shared_run, trial_for

from graspbo.store import PendingRecord, RunStore

_SPAWN = multiprocessing.get_context("spawn")


def _same(stored, index: int) -> bool:
    return {**stored.as_dict(), "created": None} == {**trial_for(index).as_dict(), "created": None}


def _run_together(target, argument_lists) -> list[int]:
    """Start one process per argument list, release them at once, return their exit codes."""
    start = _SPAWN.Event()
    processes = [
        _SPAWN.Process(target=target, args=(*args[:-1], start, args[-1]))
        for args in argument_lists
    ]
    for process in processes:
        process.start()
    start.set()  # released together so their writes interleave
    for process in processes:
        process.join(timeout=60)
    return [process.exitcode for process in processes]


def test_two_processes_writing_different_runs_into_a_new_store_both_succeed(tmp_path):
    path = str(tmp_path / "runs.db")
    n = 40
    jobs = [(path, name, list(range(n)), None) for name in ("left", "right")]
    assert _run_together(append_trials, jobs) == [0, 0]
    with RunStore(path) as store:
        assert sorted(r.name for r in store.list_runs()) == ["left", "right"]
        for name in ("left", "right"):
            trials = store.trials(name)
            assert [t.index for t in trials] == list(range(n))
            assert all(_same(t, t.index) for t in trials)


def test_two_processes_sharing_one_run_create_it_once_and_keep_every_trial(tmp_path):
    path = str(tmp_path / "runs.db")
    results = _SPAWN.Queue()
    assert _run_together(ensure_shared_run, [(path, results), (path, results)]) == [0, 0]
    assert sorted(results.get(timeout=10) for _ in range(2)) == [False, True]

    halves = [list(range(0, 30, 2)), list(range(1, 30, 2))]
    jobs = [(path, "shared", half, None) for half in halves]
    assert _run_together(append_trials, jobs) == [0, 0]
    with RunStore(path) as store:
        assert [t.index for t in store.trials("shared")] == list(range(30))


def test_a_writer_killed_with_sigkill_loses_no_reported_trial(tmp_path):
    path = str(tmp_path / "runs.db")
    total, kill_after = 400, 8
    start, reported = _SPAWN.Event(), _SPAWN.Queue()
    writer = _SPAWN.Process(
        target=append_trials, args=(path, "r", list(range(total)), start, reported)
    )
    writer.start()
    start.set()
    told = [reported.get(timeout=60) for _ in range(kill_after)]
    os.kill(writer.pid, signal.SIGKILL)
    writer.join(timeout=60)
    assert writer.exitcode == -signal.SIGKILL
    while True:  # indices that reached the pipe between the last get and the kill
        try:
            told.append(reported.get(timeout=0.5))
        except queue.Empty:
            break
    assert told == list(range(len(told)))

    with RunStore(path) as store:
        stored = store.trials("r")
        indices = [t.index for t in stored]
        # Every reported trial is there, and every stored one is whole (none half written).
        assert indices == list(range(len(indices)))
        assert len(indices) >= len(told)
        assert len(indices) < total, "the writer finished before it was killed; test is void"
        assert all(_same(t, t.index) for t in stored)
        # Resuming continues after the last stored index and ends with the exact count.
        for index in range(len(indices), len(indices) + 5):
            store.append_trial("r", trial_for(index))
        assert [t.index for t in store.trials("r")] == list(range(len(indices) + 5))


@pytest.mark.parametrize("statement", ["DELETE FROM PENDING", "COMMIT"])
def test_a_writer_killed_inside_append_leaves_the_pending_trial_and_no_trial(tmp_path, statement):
    path = str(tmp_path / "runs.db")
    trial = trial_for(0)
    row = PendingRecord(index=0, phase="init", x=trial.x, pose={"p": 1}, asked=1.0, issued=2.0)
    with RunStore(path) as store:
        store.create_run("r", {}, 0)
        store.add_pending("r", row)
    # Killed after the trial's INSERT ran and before the pending row's DELETE ran, or after both
    # and before the COMMIT: the transaction is lost as a whole.
    writer = _SPAWN.Process(target=append_killed_at, args=(path, "r", trial, statement))
    writer.start()
    writer.join(timeout=60)
    assert writer.exitcode == -signal.SIGKILL
    with RunStore(path) as store:
        assert store.trials("r") == []
        assert store.pending("r") == [row]
        # Without the kill the same append stores the trial and resolves the row at once.
        store.append_trial("r", trial)
        assert [t.index for t in store.trials("r")] == [0]
        assert store.pending("r") == []
