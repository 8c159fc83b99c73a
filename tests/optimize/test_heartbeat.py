"""owned_run: nothing written before the run is open, Ctrl-C always recorded, a live beat."""

from __future__ import annotations

import hashlib
import time

import pytest

from graspbo.optimize.heartbeat import owned_run
from graspbo.store import ReadOnlyRunStore, RunStore


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def store(tmp_path):
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        opened.create_run("r", {"kind": "optimize"})
    return path


def test_a_refusal_before_start_writes_nothing(store):
    before = _digest(store)
    with pytest.raises(ValueError), owned_run(store, "r"):
        raise ValueError("refused")
    assert _digest(store) == before


def test_ctrl_c_is_recorded_even_before_start(store):
    with pytest.raises(KeyboardInterrupt), owned_run(store, "r"):
        raise KeyboardInterrupt
    with ReadOnlyRunStore(store) as reader:
        assert reader.get_run("r").state.label == "interrupted"


def test_a_failure_after_start_is_recorded_as_failed(store):
    with pytest.raises(RuntimeError), owned_run(store, "r") as ownership:
        ownership.start()
        raise RuntimeError("boom")
    with ReadOnlyRunStore(store) as reader:
        state = reader.get_run("r").state
    assert state.label == "interrupted" and state.text.startswith("failed at ")


def test_a_started_run_is_claimed_and_beaten(store):
    with owned_run(store, "r", interval=0.05) as ownership:
        ownership.start()
        deadline = time.monotonic() + 10
        beats: set[str] = set()
        while len(beats) < 3 and time.monotonic() < deadline:
            with ReadOnlyRunStore(store) as reader:
                owner = reader.get_run("r").owner
            if owner is not None:
                beats.add(owner.beat)
            time.sleep(0.02)
    assert len(beats) >= 3  # the beat moves while the block works
    with ReadOnlyRunStore(store) as reader:
        assert reader.get_run("r").state.label == "running"  # left normally: still its own


def test_start_claims_an_existing_run_before_it_returns(store):
    # a process killed right after start() must show as gone, not as running with no owner
    with owned_run(store, "r", interval=60) as ownership:
        ownership.start()
        with ReadOnlyRunStore(store) as reader:
            owner = reader.get_run("r").owner
        assert owner is not None and owner.ended is None
