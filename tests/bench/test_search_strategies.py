"""The search-strategies benchmark's gate by rejection, run cache and pooled table (no physics)."""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np
import pytest

from grasp_peers.problems import BENCH_WEIGHTS
from peers import OPTIMIZERS
from peers.gated import REJECTED_Y, RejectionGate
from search_strategies import (
    DENSE,
    STRATEGIES,
    BenchRun,
    Job,
    LoopStrategy,
    RunCache,
    median_all,
    paired_differences,
    pooled_table,
    problem_key,
)


class Recorder:
    """A unit-cube optimizer that proposes seeded uniform points and records what it is told."""

    def __init__(self, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)
        self.told: list[tuple[np.ndarray, float]] = []

    def ask(self) -> np.ndarray:
        return self.rng.random(2)

    def tell(self, u: np.ndarray, y: float) -> None:
        self.told.append((u, y))


def left_half(u: np.ndarray) -> bool:
    return bool(u[0] < 0.5)


def test_the_gate_returns_accepted_points_and_tells_rejected_ones_zero():
    recorder = Recorder()
    gate = RejectionGate(recorder, left_half)
    accepted = []
    for _ in range(10):
        u = gate.ask()
        assert u is not None and left_half(u)
        gate.tell(u, 1.0)
        accepted.append(u)
    rejected = [(u, y) for u, y in recorder.told if not left_half(u)]
    assert len(rejected) == gate.rejected > 0
    assert all(y == REJECTED_Y for _, y in rejected)
    assert len(recorder.told) == 10 + gate.rejected
    assert gate.optimizer_seconds > 0.0


def test_the_gate_gives_up_after_its_rejections():
    recorder = Recorder()
    gate = RejectionGate(recorder, lambda u: False, max_rejections=7)
    assert gate.ask() is None
    assert gate.rejected == 7 and len(recorder.told) == 7


@pytest.mark.parametrize("key", ["tpe", "optuna-gp", "cma-es"])
def test_a_gated_peer_learns_from_rejections(key):
    if OPTIMIZERS[key].missing():
        pytest.skip(f"{key} needs {', '.join(OPTIMIZERS[key].missing())} (the compare extra)")
    gate = RejectionGate(OPTIMIZERS[key].make(2, seed=0, n_init=5), left_half)
    for _ in range(40):
        u = gate.ask()
        assert u is not None
        gate.tell(u, float(1.0 - u[1]))
    # told that the right half is worth 0, the peer stops asking there: fewer rejections in
    # 40 accepted points than the 40 a blind sampler would expect
    assert gate.rejected < 30


def bench_run(strategy: str, seed: int, y: list[float], obj: str = "ycb_mug") -> BenchRun:
    return BenchRun(object=obj, strategy=strategy, seed=seed, n_init=2, iterations=1,
                    problem="abc", y=y, closure=[False] * len(y), simulation=1.0,
                    optimizer_s=0.5, checks=0.1, wall=2.0, rejected=3)


def test_the_cache_skips_a_line_cut_short_and_appends_after_it(tmp_path):
    cache = RunCache(tmp_path / "runs.jsonl")
    first = bench_run("tpe", 0, [0.1, 0.6, 0.2])
    cache.append(first)
    with cache.path.open("a") as file:
        file.write('{"object": "ycb_mug", "stra')
    second = bench_run("tpe", 1, [0.3])
    cache.append(second)
    assert cache.load() == {first.key: first, second.key: second}


def test_a_run_cached_without_the_search_hash_is_not_taken_for_a_job(tmp_path):
    cache = RunCache(tmp_path / "runs.jsonl")
    old = asdict(bench_run("graspbo", 0, [0.4]))
    del old["search"]  # a line of a cache written before the search code was hashed
    cache.path.write_text(json.dumps(old) + "\n")
    job = Job("ycb_mug", "graspbo", 0, 2, 1, "unused", "abc", STRATEGIES["graspbo"].code())
    loaded = cache.load()
    assert len(loaded) == 1 and job.key not in loaded
    cache.append(BenchRun(**{**old, "search": job.search}))
    assert job.key in cache.load()


def test_the_search_hash_separates_graspbo_loops_from_peers():
    loop, peer = STRATEGIES["graspbo"].code(), STRATEGIES["tpe"].code()
    assert loop == STRATEGIES["paper"].code() == DENSE.code()  # one engine and loop
    assert loop != peer and len(loop) == len(peer) == 12


def test_paired_differences_match_object_and_seed():
    runs = [bench_run("graspbo", 0, [0.9]), bench_run("graspbo", 1, [0.5]),
            bench_run("tpe", 0, [0.4]), bench_run("tpe", 1, [0.7]),
            bench_run("tpe", 0, [0.2], obj="chips_can")]
    assert paired_differences(runs, "tpe") == pytest.approx([0.5, -0.2])
    table = pooled_table(runs, ["graspbo", "tpe"], {})
    # tpe: 3 runs, mean 0.433; the two pairs' mean +0.150 with its t interval
    assert "| TPE (Optuna), gated by rejection | 3 | 0.433 [" in table
    assert "| +0.150 [-4.297, 4.597] | – | – | 2 |" in table
    # graspbo: y > 0.5 at trial 1 in seed 0, never in seed 1: the median of (1, never) is never
    assert table.splitlines()[2].endswith("| 1 (1/2) | never |")


def test_the_median_over_all_runs_counts_never_as_latest():
    runs = [bench_run("tpe", s, y) for s, y in enumerate(
        [[0.6], [0.1, 0.7], [0.1, 0.1, 0.9], [0.2], [0.3]])]
    assert median_all(runs) == "3"  # 1, 2, 3, never, never
    assert median_all(runs[2:]) == "never"  # 3, never, never


def test_percent_of_the_dense_limit_is_per_object_and_paired_in_points():
    runs = [bench_run("graspbo", 0, [0.4]), bench_run("graspbo", 1, [0.5]),
            bench_run("tpe", 0, [0.2]), bench_run("tpe", 1, [0.6]),
            bench_run("graspbo", 0, [0.1], obj="chips_can"),
            bench_run("tpe", 0, [0.2], obj="chips_can")]
    limits = {"ycb_mug": 0.8, "chips_can": 0.25}
    # graspbo: 50, 62.5, 40 %; tpe: 25, 75, 80 %: differences +25, -12.5, -40 points
    assert paired_differences(runs, "tpe", limits) == pytest.approx([25.0, -12.5, -40.0])
    table = pooled_table(runs, ["graspbo", "tpe"], limits)
    half = 4.302653 * np.std([25.0, -12.5, -40.0], ddof=1) / np.sqrt(3)
    assert f"| -9.2 [{-9.1667 - half:.1f}, {-9.1667 + half:.1f}] | 3 |" in table
    assert "| 60 % [" in table  # tpe's mean of 25, 75 and 80 %


def test_every_strategy_is_scored_with_the_benchmark_weights():
    # graspbo's searches default to other weights than the paper's BO: no strategy's default
    # may decide what a run is scored with (peers run on job.config() as it comes)
    job = Job("ycb_mug", "graspbo", 0, 20, 50, "", "problem", "search")
    loops = [s for s in [*STRATEGIES.values(), DENSE] if isinstance(s, LoopStrategy)]
    configs = [job.config(), *(job.config(s.optimizer, s.strategy) for s in loops)]
    assert {"graspbo", "paper"} <= {s.strategy for s in loops}
    assert {config.weights for config in configs} == {BENCH_WEIGHTS} == {(0.0, 1.0, 0.0, 0.0)}
    assert problem_key().endswith("-w0,1,0,0")  # a run cached under other weights is redone
