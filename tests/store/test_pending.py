"""Pending trials in the run store, and the best-trial rule."""

from __future__ import annotations

import dataclasses

import pytest
from store_helpers import make_trial

from graspbo.store import (
    DuplicateTrialError,
    PendingNotFoundError,
    PendingRecord,
    RunNotFoundError,
    RunStore,
    StoreError,
    TrialRecord,
    best_trial,
)


def _pending(index: int) -> PendingRecord:
    return PendingRecord(index=index, phase="bo", x=(0.1 * index, -0.5), pose={"k": [index]},
                         asked=10.0 + index, issued=20.0 + index, optimizer=0.5)


@pytest.fixture
def store(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        yield store


def test_pending_trials_round_trip_and_are_reissued(store, tmp_path):
    store.add_pending("r", _pending(2))
    store.add_pending("r", _pending(0))
    again = store.reissue_pending("r", 2, 99.0)
    assert again == dataclasses.replace(_pending(2), issued=99.0, attempts=2)
    with RunStore(tmp_path / "runs.db") as other:
        assert other.pending("r") == [_pending(0), again]


def test_appending_a_trial_resolves_its_pending_trial_only(store, rng):
    store.add_pending("r", _pending(0))
    store.add_pending("r", _pending(1))
    store.append_trial("r", make_trial(1, rng))
    assert store.pending("r") == [_pending(0)]


def test_the_last_trial_can_finish_its_run_in_the_same_transaction(store, rng):
    store.add_pending("r", _pending(0))
    stored = store.append_trial("r", make_trial(0, rng), finish=True)
    run = store.get_run("r")
    assert (run.status, run.finished, run.n_trials) == ("finished", stored.created, 1)
    assert store.pending("r") == []


def test_pending_refusals(store, rng):
    store.add_pending("r", _pending(0))
    store.append_trial("r", make_trial(1, rng))
    with pytest.raises(DuplicateTrialError, match="is pending already"):
        store.add_pending("r", _pending(0))
    with pytest.raises(DuplicateTrialError, match="index 1 stored"):
        store.add_pending("r", _pending(1))
    with pytest.raises(PendingNotFoundError, match="no pending trial 1"):
        store.reissue_pending("r", 1, 5.0)
    with pytest.raises(RunNotFoundError):
        store.pending("missing")
    with pytest.raises(RunNotFoundError):
        store.add_pending("missing", _pending(0))
    store.finish_run("r")
    with pytest.raises(StoreError, match="accepts no more pending trials"):
        store.add_pending("r", _pending(2))
    assert store.pending("r") == [_pending(0)]


@pytest.mark.parametrize(("changes", "message"), [
    ({"index": -1}, "index"), ({"phase": "lift"}, "phase"), ({"x": (float("nan"),)}, "x"),
    ({"attempts": 0}, "attempts"), ({"issued": float("inf")}, "issued"),
])
def test_bad_pending_fields_are_refused_when_built(changes, message):
    with pytest.raises(ValueError, match=message):
        dataclasses.replace(_pending(0), **changes)


def _trial(index: int, y: float) -> TrialRecord:
    return TrialRecord(index=index, phase="bo", x=(0.0,), y=y)


def test_best_trial_is_the_highest_y_and_the_first_of_equals():
    trials = [_trial(3, 0.5), _trial(1, 0.9), _trial(0, -2.0), _trial(2, 0.9)]
    assert best_trial(trials) == _trial(1, 0.9)
    assert best_trial(reversed(trials)) == _trial(1, 0.9)
    assert best_trial([_trial(4, -1.0)]) == _trial(4, -1.0)


def test_best_trial_of_no_trials_is_an_error():
    with pytest.raises(ValueError, match="no best trial of no trials"):
        best_trial([])
