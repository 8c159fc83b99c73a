"""CSV and JSON exports: every value of every trial comes back from its own column or key."""

from __future__ import annotations

import csv
import io
import json

import pytest
from store_helpers import make_trial

from graspbo.store import RunNotFoundError, RunStore


@pytest.fixture
def filled_store(tmp_path, rng):
    store = RunStore(tmp_path / "runs.db")
    store.create_run("a", {"objective": "gr"}, 1)
    store.create_run("b", {"objective": "ar"}, 2)
    trials = {name: [make_trial(i, rng) for i in range(n)] for name, n in (("a", 4), ("b", 3))}
    for name, run_trials in trials.items():
        for trial in run_trials:
            store.append_trial(name, trial)
    yield store, trials
    store.close()


def _text(value) -> str:
    return "" if value is None else str(value)


def test_csv_has_one_row_per_trial_and_one_column_per_value(filled_store, tmp_path):
    store, trials = filled_store
    path = tmp_path / "trials.csv"
    assert store.export_csv(path) == 7
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [(r["run"], int(r["index"])) for r in rows] == [
        (name, t.index) for name, run_trials in trials.items() for t in run_trials
    ]
    for row, trial in zip(rows, [t for ts in trials.values() for t in ts], strict=True):
        assert float(row["y"]) == trial.y
        assert row["phase"] == trial.phase
        assert row["failure"] == _text(trial.failure)
        assert [float(row[f"x_{i}"]) for i in range(4)] == list(trial.x)
        assert [float(row[f"pose_position_{i}"]) for i in range(3)] == trial.pose["position"]
        assert float(row["pose_params_roll"]) == trial.pose["params"]["roll"]
        assert float(row["time_simulation"]) == trial.timings["simulation"]
        for name, value in trial.components.items():
            column = "component_y" if name == "y" else name  # "y" is the objective's column
            assert row[column] == str(value)


def test_csv_of_chosen_runs_to_a_stream(filled_store):
    store, trials = filled_store
    buffer = io.StringIO()
    assert store.export_csv(buffer, ["b"]) == len(trials["b"])
    rows = list(csv.DictReader(io.StringIO(buffer.getvalue())))
    assert {r["run"] for r in rows} == {"b"}
    with pytest.raises(RunNotFoundError):
        store.export_csv(io.StringIO(), ["zzz"])


def test_json_export_holds_runs_and_trials_as_stored(filled_store, tmp_path):
    store, _ = filled_store
    path = tmp_path / "trials.json"
    assert store.export_json(path) == 7
    document = json.loads(path.read_text())
    assert [run["name"] for run in document["runs"]] == ["a", "b"]
    for run in document["runs"]:
        assert run["config"] == store.get_run(run["name"]).config
        assert run["trials"] == [t.as_dict() for t in store.trials(run["name"])]
