"""``bench/two_engine_pick.py``'s table: counts pooled from its runs, paired differences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import two_engine_pick


def _record(obj: str, seed: int, own: tuple[int, int], both: tuple[int, int],
            changed: bool = True) -> dict:
    """A run whose picks lifted ``own`` and ``both`` times of 10 (in MuJoCo, in PyBullet)."""
    return {"object": obj, "seed": seed, "mode": "free", "engine": "pybullet",
            "other": "mujoco", "candidates": [[3, 0.9, 5, 1], [7, 0.8, 5, 5]],
            "picks": {"own": 3, "both": 7 if changed else 3},
            "fresh": {"own": {"mujoco": own[0], "pybullet": own[1]},
                      "both": {"mujoco": both[0], "pybullet": both[1]}}}


def test_the_table_pools_the_runs_and_pairs_the_picks() -> None:
    records = [_record("power_drill", 0, (2, 10), (9, 10)),
               _record("power_drill", 1, (10, 9), (10, 9), changed=False),
               _record("chips_can", 0, (10, 10), (10, 10), changed=False),
               {"object": "lego_duplo", "seed": 0, "mode": "free", "engine": "pybullet",
                "other": "mujoco", "candidates": []}]
    rows = {line.split(" | ")[0].strip("| *"): line.split(" | ")
            for line in two_engine_pick.tables(records).splitlines()[2:]}
    assert set(rows) == {"chips_can", "power_drill", "lego_duplo", "all"}
    total = rows["all"]
    assert total[1:4] == ["4", "1", "1"]  # runs, runs without a check, picks changed
    assert total[4].startswith("22/30") and total[5].startswith("29/30")  # in MuJoCo
    assert total[6].startswith("29/30") and total[7].startswith("29/30")  # in PyBullet
    gaps = np.array([0.7, 0.0, 0.0])
    half = stats.t.ppf(0.975, 2) * gaps.std(ddof=1) / np.sqrt(3)
    mean, low, high = (float(v) for v in total[8].replace("[", "").replace("]", "")
                       .replace(",", "").split())
    assert mean == pytest.approx(100 * gaps.mean(), abs=0.05)
    assert (low, high) == pytest.approx((100 * (gaps.mean() - half),
                                         100 * (gaps.mean() + half)), abs=0.05)
    assert rows["lego_duplo"][4] == "–"  # no check, no pick
