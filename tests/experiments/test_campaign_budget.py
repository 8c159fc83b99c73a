"""A campaign resumed with another budget, through ``graspbo campaign``: refused in one line
before any work (exit 2, the store unchanged), or with ``--extend-budget`` more repetitions per
cell stored and run; fewer repetitions and other BO trials are refused even then."""

from __future__ import annotations

import shutil
import sys

import pytest
from typer.testing import CliRunner

from graspbo.cli import app, main
from graspbo.experiments import CampaignConflictError, CampaignSpec
from graspbo.experiments.campaign import open_campaign
from graspbo.store import RunStore, SessionRecord

runner = CliRunner()
NAME = "objects-3+2-free"
#: A campaign of Table II's preset on one object: one optimization of 3 + 2 trials a rep.
TINY = ["objects", "--init", "3", "--iterations", "2", "--objects", "chips_can", "--mode",
        "free", "--quiet"]


def _campaign(store, *arguments: str):
    return runner.invoke(app, ["campaign", *TINY, "--store", str(store), *arguments])


@pytest.fixture(scope="module")
def one_rep(tmp_path_factory):
    """A finished campaign of one repetition per cell (kept as made: tests copy it)."""
    store = tmp_path_factory.mktemp("budget") / "runs.db"
    result = _campaign(store, "--reps", "1")
    assert result.exit_code == 0, result.output
    return store


@pytest.fixture
def store(one_rep, tmp_path):
    copy = tmp_path / "runs.db"
    shutil.copyfile(one_rep, copy)
    return copy


def _runs(store) -> dict[str, tuple[str, int]]:
    with RunStore(store) as opened:
        return {run.name: (run.status, run.n_trials) for run in opened.list_runs()}


def _record(store) -> dict:
    with RunStore(store) as opened:
        return opened.get_run(NAME).config


def _refused(store, arguments: list[str], capfd, monkeypatch) -> str:
    """The one line ``graspbo campaign`` refuses ``arguments`` with (exit 2, nothing on
    stdout), the store's runs and the campaign's record unchanged."""
    before = (_runs(store), _record(store))
    monkeypatch.setattr(sys, "argv", ["graspbo", "campaign", *TINY, "--store", str(store),
                                      *arguments])
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    assert ended.value.code == 2, (arguments, out, err)
    assert out == "" and len(err.strip().splitlines()) == 1, (out, err)
    assert (_runs(store), _record(store)) == before
    return err.strip()


@pytest.mark.parametrize(("given", "reps"), [(["--reps", "2"], 2),
                                             ([], 10)])  # the preset's
def test_more_repetitions_without_extend_budget_are_refused_up_front(store, capfd, monkeypatch,
                                                                     given, reps) -> None:
    line = _refused(store, given, capfd, monkeypatch)
    assert line == (f"graspbo: error: campaign '{NAME}' in {store} was started with another "
                    f"budget: reps 1 (now {reps}); give --extend-budget to store the new budget "
                    f"({reps} repetitions per cell), or --reps 1 to continue it as it is")


def test_extend_budget_stores_the_repetitions_and_runs_them(store) -> None:
    result = _campaign(store, "--reps", "2", "--extend-budget")
    assert result.exit_code == 0, result.output
    assert _record(store)["reps"] == 2
    runs = _runs(store)
    assert runs[NAME] == ("finished", 0)
    optimizations = sorted(name for name in runs if name != NAME)
    assert [name[-3:] for name in optimizations] == ["r00", "r01"]
    assert all(runs[name] == ("finished", 5) for name in optimizations)
    again = _campaign(store, "--reps", "2")  # the stored budget now: a plain resume
    assert again.exit_code == 0, again.output
    assert _runs(store) == runs


def test_fewer_repetitions_are_refused_even_with_extend_budget(store, capfd,
                                                               monkeypatch) -> None:
    assert _campaign(store, "--reps", "2", "--extend-budget").exit_code == 0
    for extend in ([], ["--extend-budget"]):
        line = _refused(store, ["--reps", "1", *extend], capfd, monkeypatch)
        assert line == (f"graspbo: error: campaign '{NAME}' in {store} has 2 repetitions per "
                        "cell, more than --reps 1; a budget is not reduced, even with "
                        "--extend-budget: give --reps 2 to continue it")


def test_other_bo_trials_are_refused_even_with_extend_budget(store, capfd, monkeypatch) -> None:
    for extend in ([], ["--extend-budget"]):
        line = _refused(store, ["--reps", "1", "--name", NAME, "--iterations", "4", *extend],
                        capfd, monkeypatch)
        assert line.startswith(f"graspbo: error: campaign '{NAME}' in {store} was started "
                               "with another budget: iterations 2 (now 4); the BO trials of "
                               "a campaign's optimizations are not extended")
        assert line.endswith("give --iterations 2 to continue it, or another --name for a new "
                             "campaign")


def test_a_record_made_before_reps_were_stored_takes_them_from_its_sessions(tmp_path) -> None:
    path = tmp_path / "runs.db"
    spec = CampaignSpec("objects", objects=("chips_can",), reps=1, n_init=3, iterations=2,
                        mode="free")
    old = {key: value for key, value in spec.record().items() if key != "reps"}
    with RunStore(path) as store:
        store.create_run(spec.campaign_name, old, 0)
        store.add_session(spec.campaign_name, SessionRecord(
            started="2026-01-01T00:00:00+00:00", wall_time=1.0, backend="1 process",
            machine={}, details={"reps": 1}))
        with pytest.raises(CampaignConflictError, match=r"reps 1 \(now 2\); give --extend"):
            open_campaign(store, CampaignSpec("objects", objects=("chips_can",), reps=2,
                                              n_init=3, iterations=2, mode="free"))
        assert store.get_run(spec.campaign_name).config == old
        open_campaign(store, spec)
        assert store.get_run(spec.campaign_name).config == {**old, "reps": 1}
