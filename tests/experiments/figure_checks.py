"""What every convergence figure of a report must satisfy, checked on the drawn figure."""

from __future__ import annotations

from matplotlib.figure import Figure


def legends_outside_the_figure(figure: Figure) -> list[str]:
    """The legends (by their first entry) that reach past an edge of the drawn ``figure``."""
    figure.canvas.draw()
    frame = figure.bbox
    cut = []
    for axes in figure.axes:
        box = axes.get_legend().get_window_extent()
        if box.x0 < frame.x0 or box.x1 > frame.x1 or box.y0 < frame.y0 or box.y1 > frame.y1:
            cut.append(axes.get_legend().get_texts()[0].get_text())
    return cut


def visible_trial_ticks(figure: Figure) -> list[list[float]]:
    """The trial-axis tick positions of each axes that fall within its limits."""
    figure.canvas.draw()
    ticks = []
    for axes in figure.axes:
        low, high = axes.get_xlim()
        ticks.append([float(t) for t in axes.get_xticks() if low <= t <= high])
    return ticks
