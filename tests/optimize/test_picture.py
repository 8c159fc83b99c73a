"""The captioned picture of a run's grasp: what the caption says, and that it covers nothing."""

from __future__ import annotations

import io

import numpy as np
from matplotlib import image

from graspbo.optimize.picture import CAPTION_HEIGHT, captioned_png, grasp_caption
from graspbo.sim.render import encode_png
from graspbo.store import TrialRecord


def _trial(**changes) -> TrialRecord:
    values = {"index": 7, "phase": "bo", "x": (0.0,), "y": 0.91234,
              "components": {"Q_f": 1.0, "n_c": 14}}
    return TrialRecord(**{**values, **changes})


def test_the_caption_names_object_trial_score_closure_and_contact_count() -> None:
    caption = grasp_caption("mustard_bottle", _trial())
    for part in ("mustard_bottle", "trial #7 (bo)", "y = 0.912", "force closure yes",
                 "n_c = 14", "rings"):
        assert part in caption
    failed = grasp_caption("mug", _trial(y=0.0, components={"Q_f": 0.0, "n_c": 0},
                                         failure="no_ik"))
    assert "force closure no" in failed and "no_ik" in failed


def test_the_caption_goes_under_the_picture_which_it_leaves_as_it_was() -> None:
    rgb = np.random.default_rng(0).integers(0, 256, (60, 90, 3), dtype=np.uint8)
    captioned = image.imread(io.BytesIO(captioned_png(encode_png(rgb), "a caption")),
                             format="png")
    assert captioned.shape[:2] == (60 + CAPTION_HEIGHT, 90)
    np.testing.assert_array_equal(np.round(captioned[:60, :, :3] * 255), rgb)
    band = captioned[60:, :, :3]
    assert band.min() < 0.5 < band.max()  # dark text on a light band


def test_a_long_caption_wraps_inside_the_picture_width() -> None:
    rgb = np.full((60, 240, 3), 128, dtype=np.uint8)
    caption = grasp_caption("/a/long/path/to/some/objects/bunny.obj", _trial())
    assert caption.startswith("bunny.obj, trial #7")
    captioned = image.imread(io.BytesIO(captioned_png(encode_png(rgb), caption + " " + caption)),
                             format="png")
    assert captioned.shape[0] > 60 + CAPTION_HEIGHT  # more than one line
    band = captioned[60:, :, :3]
    assert band.min() < 0.5  # text drawn
    assert band[:, :3].min() > 0.9 and band[:, -3:].min() > 0.9  # no line runs off an edge
