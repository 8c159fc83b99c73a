"""How a tactile patch is cut into contacts: whole on CLASH's fingertips, in blocks of about the
hand's contact cell on a described hand's flat pads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspbo.robots import DescribedHand, load_description
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.tactile import TactileSensor, TactileSpec

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "robots" / "wsg50.toml"


def _cover(sensor: TactileSensor) -> np.ndarray:
    counts = np.zeros((sensor.spec.rows, sensor.spec.cols), dtype=int)
    for rows, cols in sensor.blocks():
        counts[rows, cols] += 1
    return counts


def test_clash_reads_one_contact_per_fingertip() -> None:
    sensor = TactileSensor(TactileSpec(), HandSpec())
    assert sensor.blocks() == [(slice(None), slice(None))]


@pytest.mark.parametrize("rows, cols, pitch", [(4, 4, 0.006), (5, 3, 0.004), (4, 4, 0.012)])
def test_a_flat_pad_s_blocks_cover_every_taxel_once_at_about_the_cell(
        rows: int, cols: int, pitch: float) -> None:
    hand = DescribedHand.from_description(load_description(EXAMPLE))
    assert hand.contact_cell is not None
    spec = TactileSpec(rows=rows, cols=cols, pitch=pitch)
    sensor = TactileSensor(spec, hand)
    assert np.all(_cover(sensor) == 1)
    size = max(1, round(hand.contact_cell / pitch))
    largest = max((r.stop - r.start) for r, _ in sensor.blocks())
    assert largest == min(size, rows)
    assert len(sensor.blocks()) == -(-rows // size) * -(-cols // size)
