"""``graspbo report`` through the real command: a one-repetition campaign's figure and heading,
and refusals that write nothing (one line, exit 2)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from figure_checks import legends_outside_the_figure, visible_trial_ticks
from typer.testing import CliRunner

from graspbo.cli import app, main
from graspbo.experiments import plots
from graspbo.store import RunStore

runner = CliRunner()


@pytest.fixture(scope="module")
def one_rep_store(tmp_path_factory):
    """A campaign of one repetition on two objects (Table II's preset), 3 + 2 trials each."""
    store = tmp_path_factory.mktemp("one_rep") / "runs.db"
    result = runner.invoke(app, ["campaign", "objects", "--reps", "1", "--init", "3",
                                 "--iterations", "2", "--objects", "chips_can,ycb_mug",
                                 "--mode", "free", "--store", str(store), "--quiet"])
    assert result.exit_code == 0, result.output
    return store


def test_a_one_repetition_report_draws_a_whole_figure_and_counts_its_objects(
        one_rep_store, tmp_path, monkeypatch) -> None:
    drawn = []
    draw = plots.convergence_figure

    def keep(*args, **kwargs):
        drawn.append(draw(*args, **kwargs))
        return drawn[-1]

    monkeypatch.setattr(plots, "convergence_figure", keep)
    out = tmp_path / "report"
    result = runner.invoke(app, ["report", str(one_rep_store), "--out", str(out),
                                 "--no-gallery"])
    assert result.exit_code == 0, result.output
    (figure,) = drawn
    assert legends_outside_the_figure(figure) == []
    (ticks,) = visible_trial_ticks(figure)
    assert ticks[0] == 0.0 and all(t == int(t) for t in ticks), ticks
    assert figure.axes[0].get_xlim() == (-0.5, 4.5)  # trials #0 to #4
    text = (out / "results.md").read_text()
    assert "## Table II: objects-3+2-free (y_gr with w2 = 1 on the arm; 2 objects: " \
           "Pringles (chips can), Mug)" in text
    assert "three objects" not in text
    assert (out / "results" / "objects-3+2-free-convergence.png").read_bytes()[:4] == b"\x89PNG"


def _refusal(arguments: list[str], capfd, monkeypatch) -> str:
    """The one line ``graspbo ARGUMENTS`` refuses with, through the console script's entry
    point, which must exit with 2 (bad input)."""
    monkeypatch.setattr(sys, "argv", ["graspbo", *arguments])
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    assert ended.value.code == 2, (arguments, out, err)
    assert out == "" and len(err.strip().splitlines()) == 1, (out, err)
    return err.strip()


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else b"/"
            for p in sorted(folder.rglob("*"))}


def test_a_refused_report_writes_nothing(one_rep_store, tmp_path, capfd, monkeypatch) -> None:
    not_a_store = tmp_path / "bad.db"
    not_a_store.write_text("not a store\n")
    empty = tmp_path / "empty.db"
    RunStore(empty).close()
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    cases = [
        ([str(not_a_store), "--out", str(tmp_path / "r")], "is not a graspbo run store"),
        ([str(empty), "--out", str(tmp_path / "r")], "holds no campaign"),
        ([str(one_rep_store), "--out", str(tmp_path / "r"), "--campaign", "nope"],
         "no campaign named 'nope'"),
        ([str(one_rep_store), "--out", str(a_file)], f"{a_file} is not a folder"),
        ([str(one_rep_store), "--out", str(a_file / "r")], f"{a_file} is not a folder"),
        ([str(tmp_path), "--out", str(tmp_path / "r")], "is not a file"),
    ]
    before = _tree(tmp_path)
    for arguments, words in cases:
        line = _refusal(["report", *arguments], capfd, monkeypatch)
        assert line.startswith("graspbo: error:") and words in line, (arguments, line)
        assert _tree(tmp_path) == before, arguments  # no r/, no r/results/


def test_a_report_that_fails_while_drawing_leaves_the_old_one(one_rep_store, tmp_path,
                                                              monkeypatch) -> None:
    out = tmp_path / "report"
    result = runner.invoke(app, ["report", str(one_rep_store), "--out", str(out),
                                 "--no-gallery"])
    assert result.exit_code == 0, result.output
    before = _tree(tmp_path)

    def broken(*_args, **_kwargs):
        raise ValueError("the gallery's object cannot be loaded")

    monkeypatch.setattr(plots, "render_gallery", broken)
    result = runner.invoke(app, ["report", str(one_rep_store), "--out", str(out)])
    assert result.exit_code == 2 and "cannot be loaded" in result.output
    assert _tree(tmp_path) == before  # the old report whole, no staging folder left
    result = runner.invoke(app, ["report", str(one_rep_store), "--out",
                                 str(tmp_path / "new")])
    assert result.exit_code == 2 and not (tmp_path / "new").exists()
    assert _tree(tmp_path) == before


def _without_writes(folder: Path, command: list[str]) -> list[str]:
    """``command`` run where ``folder`` cannot be written: as root (whom file modes do not
    bind) in a private mount namespace where it is mounted read-only, else with its modes."""
    if os.geteuid() != 0:
        folder.chmod(0o555)
        return command
    if shutil.which("unshare") is None:
        pytest.skip("as root, this test needs unshare to mount a folder read-only")
    remount = f'mount --bind "{folder}" "{folder}" && mount -o remount,bind,ro "{folder}"'
    return ["unshare", "-m", "sh", "-c", remount + ' && exec "$@"', "sh", *command]


@pytest.mark.parametrize("where", [".", "report"])
def test_a_report_into_a_read_only_folder_is_refused_in_one_line(one_rep_store, tmp_path,
                                                                 where) -> None:
    folder = tmp_path / "read-only"
    folder.mkdir()
    out = folder / where
    command = _without_writes(folder, [sys.executable, "-m", "graspbo", "report",
                                       str(one_rep_store), "--out", str(out), "--no-gallery"])
    try:
        ended = subprocess.run(command, capture_output=True, text=True, timeout=120)
    finally:
        folder.chmod(0o755)
    if ended.returncode != 2 and "mount" in ended.stderr:
        pytest.skip(f"no read-only mount here: {ended.stderr.strip()}")
    assert ended.returncode == 2, ended.stderr
    assert ended.stdout == "" and ended.stderr.strip().splitlines() == [
        f"graspbo: error: cannot write the report to {out}: {folder} is not writable"]
    assert list(folder.iterdir()) == []
