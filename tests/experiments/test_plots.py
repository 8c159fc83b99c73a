"""Report figures as data: bands inside the score's range, no band from two runs, legends
under the axes and inside the figure, trial numbers from 0 on integer ticks, gallery titles that
are unique and grids without empty rows."""

from __future__ import annotations

import numpy as np
import pytest
from figure_checks import legends_outside_the_figure, visible_trial_ticks

from graspbo.experiments.plots import (
    Panel,
    best_per_cell,
    convergence_figure,
    gallery_figure,
    gallery_grid,
    gallery_title,
    trial_range,
)
from graspbo.experiments.results import CampaignData, Optimization, best_so_far_band
from graspbo.experiments.tables import object_name
from graspbo.sim.render import encode_png
from graspbo.store import TrialRecord


def _optimization(obj: str, rep: int, ys: list[float]) -> Optimization:
    trials = tuple(TrialRecord(index=i, phase="init", x=(0.0,), y=y,
                               components={"Q_f": 1.0, "n_c": 10 + i})
                   for i, y in enumerate(ys))
    return Optimization(run=f"c/{obj}/r{rep}", cell=f"{obj}/gr-arm", label="y_gr w2 = 1",
                        object=obj, mode="arm", objective="gr", weights=(0.0, 1.0, 0.0, 0.0),
                        world="ideal", rep=rep, seed=100 + rep, n_init=1, trials=trials,
                        finished=True)


def _panel(runs: int) -> Panel:
    # Runs that disagree as much as scores in [0, 1] can: the t-interval reaches far outside.
    curves = [np.full(6, float(i % 2)) for i in range(runs)]
    return Panel("mug", [("iso", best_so_far_band(curves))], n_init=2)


def test_the_band_stays_in_the_score_range() -> None:
    figure = convergence_figure([_panel(3), _panel(4)], ylabel="y", title="t")
    for axes in figure.axes:
        (band,) = axes.collections
        vertices = np.concatenate([path.vertices for path in band.get_paths()])
        assert vertices[:, 1].min() >= 0.0 and vertices[:, 1].max() <= 1.0


def test_two_runs_draw_no_band_and_the_legend_says_why() -> None:
    figure = convergence_figure([_panel(2)], ylabel="y", title="t")
    (axes,) = figure.axes
    assert not axes.collections
    labels = [text.get_text() for text in axes.get_legend().get_texts()]
    assert any("n=2" in label and "too few runs" in label for label in labels)
    assert any("0.5" in label for label in labels)


def test_each_legend_sits_under_its_axes() -> None:
    figure = convergence_figure([_panel(3), _panel(5)], ylabel="y", title="t")
    figure.canvas.draw()
    for axes in figure.axes:
        legend, frame = axes.get_legend().get_window_extent(), axes.get_window_extent()
        assert not legend.overlaps(frame) and legend.y1 <= frame.y0


def _one_run_panel(title: str, labels: list[str], trials: int = 5) -> Panel:
    """A campaign of one repetition: one run per line, too few for a band."""
    return Panel(title, [(label, best_so_far_band([np.linspace(0.0, 0.3, trials)]))
                         for label in labels], n_init=3)


def test_band_trials_are_numbered_from_0() -> None:
    band = best_so_far_band([np.array([0.1, 0.4, 0.2]), np.array([0.0, 0.0, 0.9])])
    assert band.trial.tolist() == [0, 1, 2]
    assert trial_range(Panel("mug", [("iso", band)], n_init=2)) == (-0.5, 2.5)


@pytest.mark.parametrize("panels", [1, 2, 5])
def test_one_repetition_gives_legends_inside_the_figure(panels) -> None:
    labels = ["Pringles (chips can)", "Mug", "Power drill (standing on its battery)"]
    figure = convergence_figure([_one_run_panel(f"object {i}", labels) for i in range(panels)],
                                ylabel="best y_gr so far", title="objects: mean best-so-far")
    assert legends_outside_the_figure(figure) == []
    for axes in figure.axes:  # and the panel is not squeezed to a sliver by its legend
        assert axes.get_window_extent().width > 0.5 * figure.bbox.width / panels


def test_the_trial_axis_has_integer_ticks_from_0_and_shades_the_initial_design() -> None:
    figure = convergence_figure([_one_run_panel("y_gr", ["Mug"])], ylabel="y", title="t")
    (ticks,) = visible_trial_ticks(figure)
    assert ticks and all(t == int(t) for t in ticks) and ticks[0] == 0.0, ticks
    (axes,) = figure.axes
    assert axes.get_xlim() == (-0.5, 4.5)
    (line,) = axes.get_lines()[:1]
    assert line.get_xdata().tolist() == [0, 1, 2, 3, 4]
    shade = axes.patches[0].get_extents()
    x0, x1 = axes.transData.inverted().transform([(shade.x0, 0), (shade.x1, 0)])[:, 0]
    assert (x0, x1) == pytest.approx((-0.5, 2.5))  # trials #0-#2: the 3 initial ones


def test_gallery_titles_are_unique_and_name_each_object_once() -> None:
    objects = ["chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo"]
    data = CampaignData("c", {"preset": "objects"},
                        [_optimization(obj, rep, [0.2, 0.3 + 0.1 * rep])
                         for obj in objects for rep in range(2)])
    best = best_per_cell(data)
    titles = [gallery_title(o) for o in best]
    assert len(titles) == len(set(titles)) == len(objects)
    for title, optimization in zip(titles, best, strict=True):
        assert title.count(object_name(optimization.object)) == 1
        assert "run r01 (seed 101), trial #1" in title and "y = 0.400" in title


@pytest.mark.parametrize(("count", "shape"), [(1, (1, 1)), (2, (1, 2)), (4, (2, 2)),
                                              (5, (2, 3)), (10, (3, 4)), (20, (4, 5))])
def test_the_gallery_grid_fits_the_number_of_pictures(count, shape) -> None:
    rows, columns = gallery_grid(count)
    assert (rows, columns) == shape
    assert rows * columns - count < columns  # only the last row has empty slots


def test_the_gallery_figure_has_one_titled_picture_per_slot() -> None:
    png = encode_png(np.full((24, 64, 3), 200, dtype=np.uint8))
    figure = gallery_figure([(f"picture {i}", png) for i in range(5)])
    shown = [axes for axes in figure.axes if axes.images]
    assert len(figure.axes) == 6 and len(shown) == 5
    assert [axes.get_title() for axes in shown] == [f"picture {i}" for i in range(5)]
    assert len({round(axes.get_position().x0, 3) for axes in figure.axes}) == 3
