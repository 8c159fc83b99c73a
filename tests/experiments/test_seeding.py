"""Seeds derive from the campaign seed and the cell only."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from graspbo.experiments import CampaignSpec, plan
from graspbo.experiments.seeding import derived_seed, optimization_seed, world_seed


@given(st.integers(0, 2**32 - 1), st.text(min_size=1, max_size=30), st.integers(0, 1000))
def test_seed_is_a_pure_function_in_range(seed: int, key: str, rep: int) -> None:
    value = optimization_seed(seed, key, rep)
    assert value == optimization_seed(seed, key, rep)
    assert 0 <= value < 2**31


def test_seed_matches_an_independent_seed_sequence() -> None:
    import hashlib

    words = tuple(int(w) for w in np.frombuffer(
        hashlib.sha256(b"cell:a/b").digest()[:16], dtype=np.uint32))
    expected = np.random.SeedSequence(7, spawn_key=(*words, 3)).generate_state(1)[0] >> 1
    assert optimization_seed(7, "a/b", 3) == expected


def test_seeds_differ_between_cells_reps_and_campaigns() -> None:
    seeds = {optimization_seed(s, k, r) for s in (0, 1) for k in ("x", "y") for r in range(5)}
    assert len(seeds) == 20
    assert world_seed(0, "mug") != world_seed(1, "mug") != world_seed(0, "lego")


def test_plan_seeds_do_not_depend_on_other_cells_or_rep_count() -> None:
    small = plan(CampaignSpec("metrics", reps=2, objects=("mug",), mode="free"))
    large = plan(CampaignSpec("metrics", reps=4, objects=("lego", "mug"), mode="free"))
    by_cell = {(t.cell_key, t.rep): t.config.seed for t in large}
    assert len(set(by_cell.values())) == len(by_cell) == 32
    for task in small:
        assert by_cell[(task.cell_key, task.rep)] == task.config.seed


def test_bad_seeds_are_refused() -> None:
    with pytest.raises(ValueError, match="non-negative"):
        derived_seed(-1, "x")
    with pytest.raises(ValueError, match="seed"):
        CampaignSpec("ablation", seed=-3)
    with pytest.raises(ValueError, match="unknown preset"):
        CampaignSpec("tables")
