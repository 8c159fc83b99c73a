"""``graspbo demo``: the grasp demo writes its pictures (grasping the built-in approximation
when the YCB meshes cannot be fetched); ``--branin`` runs the engine alone."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspbo.cli import app


def test_branin_demo_prints_one_line_per_iteration():
    result = CliRunner().invoke(app, ["demo", "--branin", "--init", "3", "--iterations", "2"])
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    steps = [line for line in lines if "/5 " in line]
    assert len(steps) == 5
    assert [s.split()[1] for s in steps] == ["init"] * 3 + ["bo"] * 2
    assert lines[-1].startswith("best y=")


@pytest.mark.slow
def test_grasp_demo_without_network_grasps_the_approximation_and_writes_pictures(
        tmp_path, private_cache, monkeypatch):
    monkeypatch.delenv("GRASPBO_YCB_DIR", raising=False)
    with socket.socket() as probe:  # the YCB mirror: a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        mirror = f"http://127.0.0.1:{probe.getsockname()[1]}"
    result = CliRunner().invoke(app, ["demo", "--init", "3", "--iterations", "1",
                                      "--out", str(tmp_path)],
                                env={"COLUMNS": "80", "GRASPBO_YCB_MIRROR": mirror})
    assert result.exit_code == 0, result.output
    fallback = [line for line in result.stderr.splitlines() if "YCB" in line]
    assert len(fallback) == 1 and fallback[0].startswith(f"cannot fetch the YCB meshes "
                                                         f"(cannot reach {mirror}/")
    assert fallback[0].endswith("using the built-in approximation of mustard_bottle; "
                                "`graspbo ycb fetch` gets the real mesh")
    assert "mustard_bottle (built-in approximation)" in result.stdout
    assert not (private_cache / "ycb").exists()
    line = next(line for line in result.output.splitlines() if line.startswith("pictures: "))
    pictures = [Path(p.strip()) for p in line.removeprefix("pictures: ").split(",")]
    assert len(pictures) == 2
    for picture in pictures:
        assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "runs.db").is_file()
    # the progress is on stderr; at 80 columns the commands to copy stay whole lines
    assert "optimizing" not in result.stdout and "optimizing" in result.stderr
    store = tmp_path / "runs.db"
    for command in ("runs best", "runs show"):
        line = next(line for line in result.stdout.splitlines() if f"graspbo {command}" in line)
        assert line.endswith(f"--store {store}")
    assert "│ answer" in result.stdout
