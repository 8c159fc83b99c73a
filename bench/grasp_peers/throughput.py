"""Evaluation throughput of a problem and a cProfile of one optimization run."""

from __future__ import annotations

import cProfile
import io
import pstats
from dataclasses import dataclass

import numpy as np

from grasp_peers.runner import RunResult, run_optimizer
from peers import GraspboOptimizer, OptimizerEntry


@dataclass(frozen=True)
class Throughput:
    """Wall time of the evaluations of a set of points."""

    label: str
    seconds: np.ndarray
    feasible: np.ndarray

    @property
    def per_second(self) -> float:
        """Evaluations per second over the whole set (total count / total time)."""
        return float(self.seconds.size / self.seconds.sum())

    def median_ms(self, feasible: bool | None = None) -> float:
        """Median milliseconds per evaluation, of all points or only (in)feasible ones."""
        selected = self.seconds if feasible is None else self.seconds[self.feasible == feasible]
        return float(1e3 * np.median(selected)) if selected.size else float("nan")

    @property
    def feasible_share(self) -> float:
        """Share of the points that were feasible (the physics was run)."""
        return float(self.feasible.mean())


def sobol_throughput(bench_problem, n_points: int, *, seed: int = 7) -> Throughput:
    """Evaluate ``n_points`` Sobol points of ``bench_problem`` and time each one."""
    sobol = GraspboOptimizer("sobol", bench_problem.dim, seed=seed)
    seconds, feasible = [], []
    for _ in range(n_points):
        u = sobol.ask()
        point = bench_problem.evaluate_unit(u)
        sobol.tell(u, point.evaluation.y)
        seconds.append(point.seconds)
        feasible.append(point.evaluation.Q_c > 0)
    return Throughput(f"{bench_problem.mode}, {bench_problem.object}", np.array(seconds),
                      np.array(feasible))


def profile_run(bench_problem, entry: OptimizerEntry, seed: int, *, n_init: int,
                n_trials: int, lines: int = 30) -> tuple[RunResult, str]:
    """Run one optimization under cProfile; the result and the top functions by cumulative time.
    """
    profiler = cProfile.Profile()
    profiler.enable()
    result = run_optimizer(bench_problem, entry, seed, n_init=n_init, n_trials=n_trials)
    profiler.disable()
    buffer = io.StringIO()
    statistics = pstats.Stats(profiler, stream=buffer)
    statistics.strip_dirs().sort_stats("cumulative").print_stats(lines)
    text = buffer.getvalue()
    # keep the table (from its header line on); the preamble names files and totals only
    start = text.find("   ncalls")
    total = next((line.strip() for line in text.splitlines() if "function calls" in line), "")
    return result, total + "\n\n" + (text[start:] if start >= 0 else text).rstrip()
