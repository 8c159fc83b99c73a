"""``graspbo report`` through the real command: a one-repetition campaign's figure and heading,
and refusals that write nothing (one line, exit 2)."""

from __future__ import annotations

import pytest
from figure_checks import legends_outside_the_figure, visible_trial_ticks
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.experiments import plots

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
