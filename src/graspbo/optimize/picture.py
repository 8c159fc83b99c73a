"""The picture of a grasp as a run reports it: the executor's views over a caption that says
which trial it is and how it scored."""

from __future__ import annotations

import io

from graspbo.store import TrialRecord

#: Height of the caption band under the picture, pixels.
CAPTION_HEIGHT = 28
#: What the rings of :func:`graspbo.sim.render.render_grasp` mark, for the caption.
RINGS = "rings: the scored contacts"


def trial_facts(trial: TrialRecord) -> str:
    """``"y = 0.937, force closure yes, n_c = 14"`` (and the failure reason, if any)."""
    components = trial.components
    closure = "yes" if components.get("Q_f") else "no"
    facts = f"y = {trial.y:.3f}, force closure {closure}, n_c = {components.get('n_c', '?')}"
    return f"{facts}, {trial.failure}" if trial.failure else facts


def grasp_caption(object_name: str, trial: TrialRecord) -> str:
    """The caption of the picture of ``trial``: object, trial number and phase, its facts."""
    return f"{object_name}, trial #{trial.index} ({trial.phase}): {trial_facts(trial)}; {RINGS}"


def captioned_png(png: bytes, caption: str, *, dpi: int = 100) -> bytes:
    """The PNG ``png`` at its own size with ``caption`` in a band of
    :data:`CAPTION_HEIGHT` pixels under it."""
    from matplotlib import image
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    picture = image.imread(io.BytesIO(png), format="png")
    height, width = picture.shape[:2]
    total = height + CAPTION_HEIGHT
    figure = Figure(figsize=(width / dpi, total / dpi), dpi=dpi)
    FigureCanvasAgg(figure)
    axes = figure.add_axes((0.0, CAPTION_HEIGHT / total, 1.0, height / total))
    axes.imshow(picture, interpolation="none")
    axes.set_axis_off()
    figure.text(0.5, CAPTION_HEIGHT / 2.0 / total, caption, ha="center", va="center",
                fontsize=9)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
