"""The convergence plot of a run: its legend covers no point and names the y = 0.5 line."""

from __future__ import annotations

import numpy as np

from graspbo.optimize.plots import convergence_data, convergence_figure


def test_the_legend_covers_no_point_and_names_the_half_line() -> None:
    rng = np.random.default_rng(1)
    # Points everywhere, the lower right corner included (where the legend used to sit).
    ys = np.concatenate([rng.random(60), [0.0, 0.02, 0.05, 0.01]])
    data = convergence_data(ys, n_init=10)
    figure = convergence_figure(data, title="a run")
    figure.canvas.draw()
    (axes,) = figure.axes
    legends = [*figure.legends, *([axes.get_legend()] if axes.get_legend() else [])]
    assert len(legends) == 1
    box = legends[0].get_window_extent()
    assert not box.overlaps(axes.get_window_extent())
    points = axes.transData.transform(np.column_stack([data.trial, data.y]))
    inside = ((points[:, 0] >= box.x0) & (points[:, 0] <= box.x1)
              & (points[:, 1] >= box.y0) & (points[:, 1] <= box.y1))
    assert not inside.any()
    labels = [text.get_text() for text in legends[0].get_texts()]
    assert any("0.5" in label for label in labels)
