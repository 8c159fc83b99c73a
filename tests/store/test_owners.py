"""The owner of a run: claim, heartbeat, release, and the state a reader derives from them."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from datetime import UTC, datetime, timedelta

import pytest

from graspbo.store import OwnerRecord, ReadOnlyRunStore, RunNotFoundError, RunStore, run_state
from graspbo.store.owners import STALE_AFTER

T0 = datetime(2026, 12, 24, 1, 0, 0, tzinfo=UTC)


def owner(host: str = "here", beat: datetime = T0, ended: str | None = None,
          reason: str | None = None) -> OwnerRecord:
    return OwnerRecord(pid=4321, host=host, started=T0.isoformat(), beat=beat.isoformat(),
                       ended=ended, reason=reason)


def test_a_finished_or_failed_run_is_what_its_status_says_whatever_its_owner():
    for status in ("finished", "failed"):
        assert run_state(status, owner(ended=T0.isoformat(), reason="interrupted"),
                         now=T0).label == status


def test_a_running_run_without_an_owner_is_running():
    assert run_state("running", None).label == "running"


def test_an_owner_that_said_it_stopped_makes_the_run_interrupted():
    state = run_state("running", owner(ended=T0.isoformat(), reason="interrupted"),
                      now=T0, host="here", exists=lambda pid: True)
    assert state.label == "interrupted"
    assert state.text == "interrupted at 2026-12-24 01:00:00 UTC"


def test_a_gone_process_of_this_host_makes_the_run_interrupted_at_once():
    alive = run_state("running", owner(), now=T0, host="here", exists=lambda pid: True)
    gone = run_state("running", owner(), now=T0, host="here", exists=lambda pid: False)
    assert alive.label == "running" and gone.label == "interrupted"
    assert "pid 4321" in gone.text


def test_another_hosts_owner_is_stale_only_after_the_silence_limit():
    def at(seconds: float) -> str:
        # the process is not looked up on another host: exists would say it is gone
        return run_state("running", owner(host="elsewhere"), now=T0 + timedelta(seconds=seconds),
                         host="here", exists=lambda pid: False).label

    assert at(STALE_AFTER - 1) == "running"
    assert at(STALE_AFTER + 1) == "stale"
    text = run_state("running", owner(host="elsewhere"),
                     now=T0 + timedelta(seconds=STALE_AFTER + 1), host="here").text
    assert text.startswith("stale since 2026-12-24 01:00:00 UTC")


def test_claim_beat_and_release_are_stored_and_read_back(tmp_path):
    path = tmp_path / "runs.db"
    with RunStore(path) as store:
        store.create_run("r", {"kind": "optimize"})
        assert store.get_run("r").owner is None
        claimed = store.claim_run("r")
        assert (claimed.pid, claimed.host) == (os.getpid(), socket.gethostname())
        store.beat("r")
        record = store.get_run("r")
        assert record.owner is not None and record.owner.beat >= claimed.beat
        assert record.state.label == "running"
        assert record.as_dict()["state"] == "running"
        store.release_run("r", "interrupted")
    with ReadOnlyRunStore(path) as reader:
        record = reader.get_run("r")
        assert record.state.label == "interrupted"
        assert record.as_dict()["state_text"].startswith("interrupted at ")
        assert [run.state.label for run in reader.list_runs()] == ["interrupted"]


def test_a_killed_owner_leaves_its_run_interrupted(tmp_path):
    path = tmp_path / "runs.db"
    with RunStore(path) as store:
        store.create_run("r", {"kind": "optimize"})
    code = ("import sys; from graspbo.store import RunStore; "
            "RunStore(sys.argv[1]).claim_run('r')")
    subprocess.run([sys.executable, "-c", code, str(path)], check=True)  # exits: pid is gone
    with ReadOnlyRunStore(path) as reader:
        assert reader.get_run("r").state.label == "interrupted"


def test_a_claim_by_another_process_replaces_the_owner_and_only_the_owner_beats(tmp_path):
    path = tmp_path / "runs.db"
    with RunStore(path) as store:
        store.create_run("r", {})
        store.claim_run("r")
        store.release_run("r", "interrupted")
        store.beat("r")  # a released run is no longer beaten
        assert store.get_run("r").state.label == "interrupted"
        store.claim_run("r")  # resumed
        assert store.get_run("r").state.label == "running"


def test_deleting_a_run_deletes_its_owner(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {})
        store.claim_run("r")
        store.finish_run("r")
        store.delete_run("r")
        store.create_run("r", {})
        assert store.get_run("r").owner is None


def test_owner_methods_refuse_an_unknown_run(tmp_path):
    with RunStore(tmp_path / "runs.db") as store, pytest.raises(RunNotFoundError):
        store.claim_run("nope")


def test_update_run_config_replaces_the_config_and_reopens_a_finished_run(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"iterations": 5})
        store.finish_run("r")
        kept = store.update_run_config("r", {"iterations": 9})
        assert kept.config == {"iterations": 9} and kept.status == "finished"
        reopened = store.update_run_config("r", {"iterations": 12}, reopen=True)
        assert reopened.config == {"iterations": 12}
        assert reopened.status == "running" and reopened.finished is None
        with pytest.raises(ValueError, match="finite"):
            store.update_run_config("r", {"iterations": float("nan")})
        assert store.get_run("r").config == {"iterations": 12}
        with pytest.raises(RunNotFoundError):
            store.update_run_config("nope", {})


def test_a_runs_check_is_owned_beaten_and_released_with_it(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {})
        store.create_run("rx", {})  # a name that starts alike is another family
        store.claim_run("r")
        store.create_run("r/robustness", {"kind": "robustness"})
        assert store.get_run("r/robustness").owner is None
        store.beat("r")  # the check started since the claim: claimed at the next beat
        assert store.get_run("r/robustness").owner is not None
        store.release_run("r", "interrupted")
        assert [run.state.label for run in store.list_runs()] == [
            "interrupted", "running", "interrupted"]
