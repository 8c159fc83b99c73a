"""Runs and trials: round trips, uniqueness, state changes and refusals of the run store."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest
from store_helpers import make_trial

import graspbo
from graspbo.store import (
    DuplicateTrialError,
    RunExistsError,
    RunNotFoundError,
    RunStore,
    StoreError,
    TrialRecord,
)


def _same_trial(stored: TrialRecord, original: TrialRecord) -> bool:
    return {**stored.as_dict(), "created": None} == {**original.as_dict(), "created": None}


def test_run_round_trip(tmp_path):
    config = {"object": "mug", "weights": [0.0, 1.0, 0.0, 0.0], "nested": {"a": [1, 2]}}
    with RunStore(tmp_path / "runs.db") as store:
        created = store.create_run("first", config, 7)
        assert created.status == "running" and created.finished is None
        assert created.code_version == graspbo.__version__
    with RunStore(tmp_path / "runs.db") as store:
        run = store.get_run("first")
    assert run.config == config
    assert run.seed == 7
    assert run.n_trials == 0
    assert run.created == created.created


def test_trials_round_trip_exactly_and_come_back_in_index_order(tmp_path, rng):
    originals = [make_trial(i, rng, phase="init" if i < 3 else "bo") for i in range(8)]
    order = rng.permutation(len(originals))
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        for position in order:
            returned = store.append_trial("r", originals[position])
            assert returned.created is not None
    with RunStore(tmp_path / "runs.db") as store:
        stored = store.trials("r")
        assert store.get_run("r").n_trials == len(originals)
    assert [t.index for t in stored] == list(range(len(originals)))
    for got, want in zip(stored, originals, strict=True):
        assert _same_trial(got, want)
        assert got.x == want.x  # floats survive the JSON round trip bit for bit


def test_runs_are_listed_in_creation_order_and_keep_their_trials_apart(tmp_path, rng):
    with RunStore(tmp_path / "runs.db") as store:
        for name in ("b", "a", "c"):
            store.create_run(name, {"name": name}, None)
        store.append_trial("a", make_trial(0, rng))
        store.append_trial("c", make_trial(0, rng))
        store.append_trial("c", make_trial(1, rng))
        runs = store.list_runs()
        assert [r.name for r in runs] == ["b", "a", "c"]
        assert [r.n_trials for r in runs] == [0, 1, 2]
        assert store.trials("b") == []


def test_duplicate_run_name_is_refused(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("same", {"v": 1}, 1)
        with pytest.raises(RunExistsError, match="already exists"):
            store.create_run("same", {"v": 2}, 2)
        assert store.get_run("same").config == {"v": 1}


def test_ensure_run_creates_once_then_returns_the_stored_run(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        run, created = store.ensure_run("resume-me", {"v": 1}, 3)
        assert created and run.seed == 3
        again, created_again = store.ensure_run("resume-me", {"v": 99}, 4)
        assert not created_again
        assert again.config == {"v": 1} and again.seed == 3
        assert again.created == run.created


def test_ensure_run_reopens_a_failed_run(tmp_path):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        assert store.finish_run("r", "failed").status == "failed"
        run, created = store.ensure_run("r", {}, 0)
        assert not created
        assert run.status == "running" and run.finished is None


def test_duplicate_trial_index_is_refused_and_the_stored_trial_kept(tmp_path, rng):
    first, second = make_trial(4, rng), make_trial(4, rng)
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        store.append_trial("r", first)
        with pytest.raises(DuplicateTrialError, match="already has trial index 4"):
            store.append_trial("r", second)
        (stored,) = store.trials("r")
    assert _same_trial(stored, first)


def test_stored_trials_cannot_be_changed_even_with_raw_sql(tmp_path, rng):
    path = tmp_path / "runs.db"
    with RunStore(path) as store:
        store.create_run("r", {}, 0)
        store.append_trial("r", make_trial(0, rng))
    connection = sqlite3.connect(path)
    try:
        with pytest.raises(sqlite3.IntegrityError, match="immutable"):
            connection.execute("UPDATE trials SET y = 2.0")
        with pytest.raises(sqlite3.IntegrityError, match="immutable"):
            connection.execute("DELETE FROM trials")
    finally:
        connection.close()


def test_finish_run_records_the_time_and_closes_the_run(tmp_path, rng):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        store.append_trial("r", make_trial(0, rng))
        finished = store.finish_run("r")
        assert finished.status == "finished"
        assert finished.finished is not None and finished.finished >= finished.created
        assert store.finish_run("r") == finished  # idempotent
        with pytest.raises(StoreError, match="finished and accepts no more trials"):
            store.append_trial("r", make_trial(1, rng))
        with pytest.raises(StoreError, match="cannot become failed"):
            store.finish_run("r", "failed")
        with pytest.raises(ValueError, match="'finished' or 'failed'"):
            store.finish_run("r", "running")
        assert store.get_run("r").n_trials == 1


def test_missing_runs_are_reported_with_the_known_names(tmp_path, rng):
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("known", {}, 0)
        for call in (
            lambda: store.get_run("nope"),
            lambda: store.trials("nope"),
            lambda: store.append_trial("nope", make_trial(0, rng)),
            lambda: store.finish_run("nope"),
        ):
            with pytest.raises(RunNotFoundError, match="no run named 'nope'"):
                call()
        with pytest.raises(RunNotFoundError, match="'known'"):
            store.get_run("nope")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"index": -1}, "non-negative integer"),
        ({"index": 1.5}, "non-negative integer"),
        ({"phase": "warmup"}, "phase"),
        ({"y": float("nan")}, "y must be finite"),
        ({"x": (0.0, float("inf"))}, "x must be finite"),
    ],
)
def test_bad_trial_fields_are_refused_when_built(changes, message):
    fields = {"index": 0, "phase": "init", "x": (0.0, 1.0), "y": 0.5}
    with pytest.raises(ValueError, match=message):
        TrialRecord(**{**fields, **changes})


@pytest.mark.parametrize(
    "changes",
    [
        {"components": {"bad": float("nan")}},
        {"pose": {"p": object()}},
        {"components": {"a": {1, 2}}},
    ],
)
def test_non_json_trial_contents_are_refused_and_nothing_is_stored(tmp_path, changes):
    trial = TrialRecord(index=0, phase="init", x=(0.0,), y=0.0, **changes)
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        with pytest.raises(ValueError, match="JSON"):
            store.append_trial("r", trial)
        assert store.trials("r") == []


@pytest.mark.parametrize(
    ("name", "config", "seed"),
    [("", {}, 0), ("r", [1, 2], 0), ("r", {"a": float("inf")}, 0), ("r", {}, 1.5), ("r", {}, True)],
)
def test_bad_run_fields_are_refused(tmp_path, name, config, seed):
    with RunStore(tmp_path / "runs.db") as store:
        with pytest.raises(ValueError):
            store.create_run(name, config, seed)
        assert store.list_runs() == []


def test_a_closed_store_says_so(tmp_path):
    store = RunStore(tmp_path / "runs.db")
    store.close()
    with pytest.raises(StoreError, match="closed"):
        store.list_runs()


def test_trial_created_times_increase_with_appends(tmp_path):
    rng = np.random.default_rng(0)
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {}, 0)
        for i in range(5):
            store.append_trial("r", make_trial(i, rng))
        times = [t.created for t in store.trials("r")]
    assert times == sorted(times)
