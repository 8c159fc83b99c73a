"""The picture of a grasp as a run reports it: the executor's views over a caption that says
which trial it is and how it scored."""

from __future__ import annotations

import io
import textwrap
from pathlib import Path

from graspbo.store import TrialRecord

#: Height of the caption band under the picture, pixels (one line of text).
CAPTION_HEIGHT = 28
#: Height added to the band by each further line of a wrapped caption, pixels.
LINE_HEIGHT = 13
#: Width of one character of the caption's 9-point font at 100 dpi, pixels (generous).
CHARACTER_WIDTH = 7.5
#: What the rings of :func:`graspbo.sim.render.render_grasp` mark, for the caption.
RINGS = "rings: the scored contacts"


def trial_facts(trial: TrialRecord) -> str:
    """``"y = 0.937, force closure yes, n_c = 14"`` (and the failure reason, if any)."""
    components = trial.components
    closure = "yes" if components.get("Q_f") else "no"
    facts = f"y = {trial.y:.3f}, force closure {closure}, n_c = {components.get('n_c', '?')}"
    return f"{facts}, {trial.failure}" if trial.failure else facts


def grasp_caption(object_name: str, trial: TrialRecord) -> str:
    """The caption of the picture of ``trial``: object (a catalogue name, or a path's file
    name), trial number and phase, its facts."""
    label = Path(object_name).name
    return f"{label}, trial #{trial.index} ({trial.phase}): {trial_facts(trial)}; {RINGS}"


def captioned_png(png: bytes, caption: str, *, dpi: int = 100) -> bytes:
    """The PNG ``png`` at its own size with ``caption`` in a band under it: one line in
    :data:`CAPTION_HEIGHT` pixels, a caption too long for the width wrapped onto more lines."""
    from matplotlib import image
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    picture = image.imread(io.BytesIO(png), format="png")
    height, width = picture.shape[:2]
    lines = textwrap.wrap(caption, width=max(10, int(width / CHARACTER_WIDTH))) or [""]
    band = CAPTION_HEIGHT + LINE_HEIGHT * (len(lines) - 1)
    total = height + band
    figure = Figure(figsize=(width / dpi, total / dpi), dpi=dpi)
    FigureCanvasAgg(figure)
    axes = figure.add_axes((0.0, band / total, 1.0, height / total))
    axes.imshow(picture, interpolation="none")
    axes.set_axis_off()
    figure.text(0.5, band / 2.0 / total, "\n".join(lines), ha="center", va="center",
                fontsize=9, linespacing=1.2)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
