"""The ``graspbo demo`` command (Branin BO) prints one line per iteration."""

from __future__ import annotations

from typer.testing import CliRunner

from graspbo.cli import app


def test_demo_prints_one_line_per_iteration():
    result = CliRunner().invoke(app, ["demo", "--n-init", "3", "--iterations", "2"])
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    steps = [line for line in lines if "/5 " in line]
    assert len(steps) == 5
    assert [s.split()[1] for s in steps] == ["init"] * 3 + ["bo"] * 2
    assert lines[-1].startswith("best y=")


def test_demo_rejects_bad_learner():
    result = CliRunner().invoke(app, ["demo", "--hyperparameters", "nuts"])
    assert result.exit_code == 2
    assert "hyperparameters" in result.output
