"""``graspbo demo``: the grasp demo writes its pictures; ``--branin`` runs the engine alone."""

from __future__ import annotations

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
def test_grasp_demo_writes_pictures(tmp_path):
    result = CliRunner().invoke(app, ["demo", "--init", "3", "--iterations", "1",
                                      "--out", str(tmp_path)], env={"COLUMNS": "400"})
    assert result.exit_code == 0, result.output
    line = next(line for line in result.output.splitlines() if line.startswith("pictures: "))
    pictures = [Path(p.strip()) for p in line.removeprefix("pictures: ").split(",")]
    assert len(pictures) == 2
    for picture in pictures:
        assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "runs.db").is_file()
