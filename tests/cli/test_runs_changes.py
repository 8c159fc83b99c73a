"""``graspbo runs delete`` and ``graspbo runs rename``: whole runs with their child runs and
folders; bad input is one line on stderr, exit code 2, the store byte-identical."""

from __future__ import annotations

import io
import json
import shutil
import sys
from pathlib import Path

import pytest
from test_hardening import digest, graspbo, listing, one_line_exit_2

from graspbo.store import RunStore, TrialRecord
from graspbo.store.run_files import files_dir


@pytest.fixture
def store(tmp_path: Path) -> Path:
    """``mug`` (2 trials, a picture) with child ``mug/robustness`` (1 trial), finished;
    ``study`` running."""
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        for name, n in (("mug", 2), ("mug/robustness", 1), ("study", 0)):
            opened.create_run(name, {"kind": "optimize"}, 0)
            for index in range(n):
                opened.append_trial(name, TrialRecord(index=index, phase="init", x=(0.1,),
                                                      y=0.5))
            if name != "study":
                opened.finish_run(name)
    files_dir(path, "mug").mkdir(parents=True)
    (files_dir(path, "mug") / "best_grasp.png").write_bytes(b"png")
    return path


def _names(capfd, monkeypatch, store: Path) -> list[str]:
    code, out, _ = graspbo(capfd, monkeypatch, "runs", "list", "--store", str(store),
                           "--format", "json")
    assert code == 0
    return [row["name"] for row in json.loads(out)]


def test_runs_delete_removes_a_run_with_its_children_and_folder(store, capfd,
                                                                monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "runs", "delete", "mug", "--recursive",
                             "--yes", "--store", str(store))
    assert code == 0, err
    assert out.strip() == "deleted run 'mug' and 1 child run (3 trials)"
    assert _names(capfd, monkeypatch, store) == ["study"]
    assert not files_dir(store, "mug").exists()
    code, _, err = graspbo(capfd, monkeypatch, "runs", "delete", "study", "--force", "--yes",
                           "--store", str(store))
    assert code == 0, err
    assert _names(capfd, monkeypatch, store) == []


def test_runs_delete_asks_first_and_a_no_changes_nothing(store, capfd, monkeypatch) -> None:
    before = digest(store)
    monkeypatch.setattr(sys, "stdin", io.StringIO("n\n"))
    code, out, err = graspbo(capfd, monkeypatch, "runs", "delete", "mug", "--recursive",
                             "--store", str(store))
    assert code == 1 and "delete run 'mug' and 1 child run (3 trials)" in out
    assert err.strip() == "graspbo: error: nothing deleted"
    assert digest(store) == before and files_dir(store, "mug").is_dir()


def test_runs_rename_moves_a_run_with_its_children_and_folder(store, capfd,
                                                              monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "runs", "rename", "mug", "cup",
                             "--store", str(store))
    assert code == 0, err
    assert out.strip() == "renamed run 'mug' and 1 child run to 'cup'"
    assert _names(capfd, monkeypatch, store) == ["cup", "cup/robustness", "study"]
    assert (files_dir(store, "cup") / "best_grasp.png").read_bytes() == b"png"
    assert not files_dir(store, "mug").exists()


@pytest.mark.parametrize(("args", "words"), [
    (["delete", "mug", "--yes"], ["'mug' has 1 child run(s)", "--recursive"]),
    (["delete", "study", "--yes"], ["'study' is running", "--force"]),
    (["delete", "ghost", "--yes"], ["no run named 'ghost'"]),
    (["rename", "mug", "../up"], ["new run name", "'../up'"]),
    (["rename", "mug", "study"], ["'study' exists"]),
    (["rename", "mug/robustness", "r"], ["rename that run"]),
    (["rename", "study", "s2"], ["'study' is running", "--force"]),
    (["rename", "ghost", "g2"], ["no run named 'ghost'"]),
])
def test_a_refused_delete_or_rename_is_one_line_and_changes_nothing(store, capfd, monkeypatch,
                                                                   args, words) -> None:
    before, files = digest(store), listing(store.parent)
    code, out, err = graspbo(capfd, monkeypatch, "runs", *args, "--store", str(store))
    one_line_exit_2(code, err, *words)
    assert out == ""
    assert digest(store) == before and listing(store.parent) == files


def test_a_refusal_leaves_a_store_of_an_older_schema_unupgraded(tmp_path, capfd,
                                                                monkeypatch) -> None:
    old = tmp_path / "runs.db"
    shutil.copyfile(Path(__file__).parents[1] / "store" / "data" /
                    "schema_v2_with_sessions.db", old)
    before = digest(old)
    code, _, err = graspbo(capfd, monkeypatch, "runs", "rename", "objects-5+5", "objects",
                           "--store", str(old))
    one_line_exit_2(code, err, "is a campaign")
    assert digest(old) == before
