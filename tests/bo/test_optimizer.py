"""Ask/tell optimizers: determinism, resume, batches, bad input, and Branin convergence."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from graspbo.bo import (
    AcquisitionSearch,
    BayesianOptimizer,
    NoObservationsError,
    RandomSearch,
    SobolSearch,
    Space,
)
from graspbo.bo.testfunctions import BRANIN

FAST = AcquisitionSearch(n_candidates=256, n_polish=2, n_local=1, max_iter=30)
SPACE = Space.box([-1.0, 0.0, 2.0], [1.0, 5.0, 3.0])


def objective(x):
    return float(-np.sum((SPACE.to_unit(x) - 0.3) ** 2) + 0.1 * np.sin(7 * x[0]))


def run(opt, n):
    asks = []
    for _ in range(n):
        x = opt.ask()
        asks.append(x)
        opt.tell(x, objective(x))
    return np.array(asks)


def make(**kw):
    base = {"n_init": 5, "seed": 11, "search": FAST, "hyperparameters": "map"}
    base.update(kw)
    return BayesianOptimizer(SPACE, **base)


@pytest.mark.parametrize("hp", ["map", "ml2", "mcmc"])
def test_same_seed_same_asks_other_seed_other_asks(hp):
    kw = {"hyperparameters": hp, "n_samples": 3}
    a, b = run(make(**kw), 9), run(make(**kw), 9)
    np.testing.assert_array_equal(a, b)
    c = run(make(seed=12, **kw), 9)
    assert not np.allclose(a, c)
    assert np.all(a >= SPACE.lower) and np.all(a <= SPACE.upper)


def test_same_seed_same_asks_in_a_fresh_process():
    code = (
        "import numpy as np\n"
        "from graspbo.bo import BayesianOptimizer, Space, AcquisitionSearch\n"
        "s = Space.box([0, 0], [1, 1])\n"
        "o = BayesianOptimizer(s, n_init=3, seed=4, n_samples=2,\n"
        "    search=AcquisitionSearch(n_candidates=64, n_polish=1, n_local=1, max_iter=10))\n"
        "for _ in range(5):\n"
        "    x = o.ask(); o.tell(x, float(np.sin(5 * x[0]) + x[1]))\n"
        "print(repr(o.observations[0].tolist()))\n"
    )
    outs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout for _ in range(2)]
    assert outs[0] == outs[1] and outs[0].startswith("[[")


def test_initial_design_then_bo_and_phase():
    opt = make()
    design = SPACE.from_unit(opt.design())
    for i in range(5):
        assert opt.next_phase == "init"
        x = opt.ask()
        np.testing.assert_array_equal(x, design[i])
        opt.tell(x, objective(x))
    assert opt.next_phase == "bo"
    x = opt.ask()
    assert not np.any(np.all(np.isclose(design, x), axis=1))


@pytest.mark.parametrize("gated", [False, True])
def test_ask_timings_split_a_model_ask_and_are_empty_for_the_design(gated):
    def feasible(points):  # a predicate that takes a known time per call
        time.sleep(0.002)
        return SPACE.to_unit(points)[:, 0] < 0.8

    opt = make(hyperparameters="mcmc", feasible=feasible if gated else None)
    run(opt, 5)
    assert opt.ask_timings == {}  # the design's last point
    start = time.perf_counter()
    opt.ask()
    wall = time.perf_counter() - start
    timings = opt.ask_timings
    phases = {"hyperparameters", "surrogate", "global", "local"} | ({"feasibility"} if gated
                                                                       else set())
    assert set(timings) == phases
    assert all(seconds > 0.0 for seconds in timings.values())
    assert sum(timings.values()) <= wall
    if gated:  # the proposal was checked, at 2 ms a call
        assert timings["feasibility"] >= 0.002


def test_rebuild_from_pairs_skips_design_and_repeats_point_estimate_run():
    first = make(relearn_every=3)
    run(first, 11)
    xs, ys = first.observations
    rebuilt = make(relearn_every=3)
    rebuilt.tell(xs, ys)
    assert rebuilt.next_phase == "bo"
    np.testing.assert_array_equal(rebuilt.ask(), first.ask())
    partial = make()
    partial.tell(xs[:2], ys[:2])
    np.testing.assert_array_equal(partial.ask(), SPACE.from_unit(partial.design()[2]))


def test_state_dict_json_round_trip_repeats_mcmc_run():
    opt = make(hyperparameters="mcmc", n_samples=3)
    run(opt, 8)
    state = json.loads(json.dumps(opt.state_dict()))
    restored = BayesianOptimizer.from_state(state)
    assert restored.settings == opt.settings and restored.seed == opt.seed
    np.testing.assert_array_equal(restored.hyperparameter_samples, opt.hyperparameter_samples)
    for _ in range(3):
        x, y = opt.ask(), restored.ask()
        np.testing.assert_array_equal(x, y)
        opt.tell(x, objective(x))
        restored.tell(y, objective(y))
    with pytest.raises(ValueError, match="not a RandomSearch"):
        RandomSearch.from_state(state)


@pytest.mark.parametrize("strategy", ["constant_liar", "kriging_believer"])
def test_batch_points_are_distinct_fresh_and_start_with_the_design(strategy):
    opt = make(batch_strategy=strategy)
    first = opt.ask(batch=7)  # 5 design points + 2 from the model
    np.testing.assert_array_equal(first[:5], SPACE.from_unit(opt.design()))
    opt.tell(first, [objective(x) for x in first])
    batch = opt.ask(batch=4)
    assert batch.shape == (4, 3)
    everything = np.vstack([first, batch])
    gaps = np.abs(everything[:, None, :] - everything[None, :, :]).max(axis=2)
    assert np.all(gaps[~np.eye(len(everything), dtype=bool)] > 1e-6)


def test_duplicates_and_constant_values_work():
    opt = make()
    x = np.array([0.0, 1.0, 2.5])
    opt.tell(np.tile(x, (6, 1)), np.full(6, 2.0))
    opt.tell(np.array([0.5, 4.0, 2.1]), 2.0)
    nxt = opt.ask()
    assert np.all(np.isfinite(nxt))
    seen = opt.observations[0]
    assert np.abs(seen - nxt).max(axis=1).min() > 1e-6


def test_flat_data_asks_fill_the_space_instead_of_the_corners():
    # a grasp search where nothing has touched the object: every y is 0
    space = Space.box([0.0] * 4, [1.0] * 4)
    opt = BayesianOptimizer(space, n_init=10, seed=3)
    for _ in range(40):
        x = opt.ask()
        opt.tell(x, 0.0)
    later = opt.observations[0][10:]
    near_boundary = np.mean(np.any((later < 0.02) | (later > 0.98), axis=1))
    # uniform points in 4-D lie that close to a face with probability 1 - 0.96**4 = 0.15
    assert near_boundary < 0.35
    gaps = np.abs(later[:, None, :] - later[None, :, :]).max(axis=2)
    assert gaps[~np.eye(len(later), dtype=bool)].min() > 1e-3
    # the first informative value switches the model back on: the next ask is no longer
    # the space-filling continuation's next point
    filler = BayesianOptimizer(space, n_init=10, seed=3)
    filler.tell(*opt.observations)
    opt.tell(later[-1] * 0.5 + 0.25, 1.0)
    assert not np.allclose(opt.ask(), filler.ask())


def test_minimize_direction_and_best():
    opt = make(direction="minimize")
    with pytest.raises(NoObservationsError):
        _ = opt.best
    pts = SPACE.from_unit(np.array([[0.1] * 3, [0.5] * 3, [0.9] * 3]))
    opt.tell(pts, [3.0, -1.0, 2.0])
    x, y = opt.best
    assert y == -1.0 and np.array_equal(x, pts[1])
    maxi = make()
    maxi.tell(pts, [3.0, -1.0, 2.0])
    assert maxi.best[1] == 3.0


@pytest.mark.parametrize("x, y, match", [
    ([0.0, 1.0, 2.5], np.nan, "finite"),
    ([0.0, 1.0, 2.5], np.inf, "finite"),
    ([0.0, 1.0, 3.5], 1.0, "outside"),
    ([0.0, 1.0], 1.0, "shape"),
    ([[0.0, 1.0, 2.5]], [1.0, 2.0], "needs Y"),
    ([0.0, 1.0, 2.5], [1.0, 2.0], "one scalar"),
])
def test_bad_tell_is_rejected_and_changes_nothing(x, y, match):
    opt = make()
    with pytest.raises(ValueError, match=match):
        opt.tell(x, y)
    assert opt.n_observations == 0


@pytest.mark.parametrize("kw, match", [
    ({"n_init": 0}, "n_init"),
    ({"hyperparameters": "nuts"}, "hyperparameters"),
    ({"acquisition": "pi"}, "acquisition"),
    ({"direction": "up"}, "direction"),
    ({"seed": -1}, "seed"),
    ({"relearn_every": 0}, "relearn_every"),
])
def test_bad_settings(kw, match):
    with pytest.raises(ValueError, match=match):
        make(**kw)


def test_bad_batch():
    with pytest.raises(ValueError, match="batch"):
        make().ask(batch=0)


def test_ucb_acquisition_and_lhs_design():
    opt = make(acquisition="ucb", initial_design="lhs")
    u = opt.design()
    # Latin hypercube: one point per fifth of every axis
    assert all(sorted(np.floor(u[:, k] * 5).astype(int)) == list(range(5)) for k in range(3))
    asks = run(opt, 8)
    assert np.all(np.isfinite(asks))


@pytest.mark.parametrize("cls", [RandomSearch, SobolSearch])
def test_baselines_are_deterministic_and_batch_equals_sequence(cls):
    a, b = cls(SPACE, seed=3), cls(SPACE, seed=3)
    batch = a.ask(batch=4)
    seq = run(b, 4)
    np.testing.assert_array_equal(batch, seq)
    assert np.all(seq >= SPACE.lower) and np.all(seq <= SPACE.upper)
    restored = cls.from_state(json.loads(json.dumps(b.state_dict())))
    np.testing.assert_array_equal(restored.ask(), b.ask())
    assert cls(SPACE, seed=4).ask().tolist() != cls(SPACE, seed=3).ask().tolist()


def test_sobol_search_is_balanced():
    opt = SobolSearch(SPACE, seed=0)
    u = SPACE.to_unit(run(opt, 16))
    for k in range(3):  # each of the 8 bins of every axis holds 2 of the first 16 points
        assert np.all(np.bincount(np.floor(u[:, k] * 8).astype(int), minlength=8) == 2)


def test_engine_import_does_not_load_pybullet():
    code = ("import sys\nfrom graspbo.bo import BayesianOptimizer\n"
            "print('pybullet' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"


@pytest.mark.slow
def test_branin_20_sobol_plus_50_bo_reaches_the_minimum_in_4_of_5_seeds():
    f = BRANIN
    hits = []
    for seed in range(5):
        opt = BayesianOptimizer(f.space, n_init=20, seed=seed, direction="minimize")
        for _ in range(70):
            x = opt.ask()
            opt.tell(x, f(x))
        hits.append(opt.best[1] - f.minimum < 0.05)
    assert sum(hits) >= 4, hits
