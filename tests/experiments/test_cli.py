"""The campaign and report commands: a tiny campaign of every preset, its report, bad input."""

from __future__ import annotations

import re
import sys

import pytest
from typer.testing import CliRunner

from graspbo.cli import app, main
from graspbo.experiments.presets import PRESETS
from graspbo.experiments.results import campaign_names, load_campaign
from graspbo.experiments.tasks import touches
from graspbo.store import RunStore

runner = CliRunner()


def _check_stored_campaigns(store) -> None:
    with RunStore(store) as opened:
        names = campaign_names(opened)
        assert len(names) == len(PRESETS)
        for name in names:
            data = load_campaign(opened, name)
            assert data.optimizations and all(o.finished for o in data.optimizations)
            assert all(len(o.trials) == 5 for o in data.optimizations)
            assert data.sessions and data.wall_time > 0
            if data.preset in ("transfer", "real"):
                assert all(len(o.lift_real) == 1 for o in data.optimizations)
            if data.preset == "real":
                assert all(o.world == "perturbed" for o in data.optimizations)
                assert all(o.lift_trials or not any(touches(t) for t in o.trials)
                           for o in data.optimizations)


@pytest.mark.slow
def test_campaigns_and_report_render(tmp_path, ycb_dir) -> None:
    store = tmp_path / "runs.db"
    common = ["--reps", "1", "--init", "3", "--iterations", "2", "--objects", "chips_can",
              "--mode", "free", "--store", str(store), "--ycb-dir", ycb_dir]
    for preset in PRESETS:
        extra = ["--transfer", "transfer-3+2-free"] if preset == "real" else []
        result = runner.invoke(app, ["campaign", preset, *common, *extra])
        if preset == "real" and result.exit_code == 2:
            # No transfer optimum lifted in this tiny budget: the weights are undefined.
            assert "no successful lift" in result.output
            result = runner.invoke(app, ["campaign", preset, *common,
                                         "--weights", "0.25,0.25,0.25,0.25"])
        assert result.exit_code == 0, result.output
        assert re.search(r"best y \d\.\d{3}", result.output)
    _check_stored_campaigns(store)
    again = runner.invoke(app, ["campaign", "ablation", *common])
    assert again.exit_code == 0 and "already finished: skipped" in again.output
    out = tmp_path / "report"
    result = runner.invoke(app, ["report", str(store), "--out", str(out)])
    assert result.exit_code == 0, result.output
    text = (out / "results.md").read_text()
    for table in ("Table I.", "Table II.", "Table III.", "Table IV.", "Table V."):
        assert table in text
    # ours (paper); the chips can is not in the paper's Table I, so its cells read "(–)".
    assert re.search(r"\| Pringles \(chips can\) \| Mean \| \d\.\d{3} \(–\) \|", text)
    pictures = sorted(p.name for p in (out / "results").iterdir())
    assert sum(name.endswith("-convergence.png") for name in pictures) == len(PRESETS)
    assert sum(name.endswith("-gallery.png") for name in pictures) == len(PRESETS)
    for name in pictures:
        assert (out / "results" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_input_is_one_line_with_exit_code_2(tmp_path, capfd, monkeypatch) -> None:
    store = tmp_path / "runs.db"
    cases = [
        ["campaign", "tables", "--store", str(store)],
        ["campaign", "ablation", "--reps", "0", "--store", str(store)],
        ["campaign", "ablation", "--mode", "hover", "--store", str(store)],
        ["campaign", "ablation", "--workers", "0", "--store", str(store)],
        ["campaign", "real", "--weights", "0.5,0.6,0,0", "--store", str(store)],
        ["campaign", "ablation", "--weights", "1,0,0,0", "--store", str(store)],
        ["report", str(tmp_path / "missing.db"), "--out", str(tmp_path / "out")],
    ]
    for arguments in cases:
        # Through the console script's entry point, which turns usage errors into one line.
        monkeypatch.setattr(sys, "argv", ["graspbo", *arguments])
        with pytest.raises(SystemExit) as ended:
            main()
        out, err = capfd.readouterr()
        assert ended.value.code == 2, (arguments, out, err)
        lines = (out + err).strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("graspbo: error:"), (out, err)
    assert not store.exists()


def test_a_name_taken_by_another_kind_of_run_is_one_line_without_a_bar(tmp_path, capfd,
                                                                        monkeypatch) -> None:
    store = tmp_path / "runs.db"
    with RunStore(store) as opened:
        opened.create_run("taken", {"kind": "optimize", "object": "mug"}, 0)
    before = store.read_bytes()
    monkeypatch.setattr(sys, "argv", ["graspbo", "campaign", "ablation", "--name", "taken",
                                      "--store", str(store)])
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    assert ended.value.code == 2
    lines = (out + err).strip().splitlines()
    assert len(lines) == 1 and "is of kind 'optimize', not a campaign" in lines[0], (out, err)
    assert store.read_bytes() == before
