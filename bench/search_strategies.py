"""Search strategies on the grasp objective: gated BO (graspbo's default) against the paper's
plain BO and gated random and Sobol search, at equal budgets of 20 + 50 trials.

Every run is a full ``graspbo optimize`` loop (arm mode, y_gr with w2 = 1, YCB meshes) without
its lift test. For each object and strategy the table gives the mean final best y with a 95 %
interval over seeds, the runs that found no force-closure grasp, the median number of
executed trials to the first y > 0.5, and the optimizer's time over the simulation's.

Run: ``python bench/search_strategies.py --seeds 5 --workers 2 --output docs/bench_search.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from graspbo.experiments.results import mean_ci

OBJECTS = ("mustard_bottle", "ycb_mug", "chips_can", "power_drill", "lego_duplo")
#: name -> (optimizer, strategy)
STRATEGIES = {
    "graspbo BO (gated, surface prior)": ("bo", "graspbo"),
    "paper BO (infeasible poses cost trials)": ("bo", "paper"),
    "random search, gated": ("random", "graspbo"),
    "Sobol search, gated": ("sobol", "graspbo"),
}
DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "ycb"


@dataclass(frozen=True)
class BenchRun:
    """One run: its trial values and closures, and where its time went (seconds)."""

    object: str
    optimizer: str
    strategy: str
    seed: int
    y: list[float]
    closure: list[bool]
    simulation: float
    optimizer_s: float
    checks: float
    wall: float


def one_run(job: tuple[str, str, str, int, str]) -> BenchRun:
    """One 70-trial optimization; its trial values, closures and timings."""
    obj, optimizer, strategy, seed, ycb_dir = job
    from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
    from graspbo.store import RunStore

    config = OptimizeConfig(object=obj, mode="arm", seed=seed, optimizer=optimizer,
                            strategy=strategy, ycb_dir=ycb_dir, lift_best=False)
    with tempfile.TemporaryDirectory() as directory, \
            RunStore(Path(directory) / "runs.db") as store, GraspProblem(config) as problem:
        start = time.perf_counter()
        trials = run_loop(problem, store, "bench").trials
        wall = time.perf_counter() - start
    return BenchRun(
        object=obj, optimizer=optimizer, strategy=strategy, seed=seed,
        y=[t.y for t in trials], closure=[t.components.get("Q_f") == 1.0 for t in trials],
        simulation=sum(t.timings["simulation"] for t in trials),
        optimizer_s=sum(t.timings["optimizer"] for t in trials),
        checks=sum(t.timings.get("checks", 0.0) for t in trials), wall=wall,
    )


def first_above(y: list[float], threshold: float = 0.5) -> int | None:
    """Executed trials until the first y above ``threshold`` (1-based)."""
    hits = np.flatnonzero(np.array(y) > threshold)
    return int(hits[0]) + 1 if hits.size else None


def table(results: list[BenchRun]) -> str:
    """The markdown table of every object and strategy."""
    lines = ["| object | strategy | final best y, mean [95 % CI] | runs without force closure "
             "| median trials to y > 0.5 (runs reaching it) | optimizer / simulation | "
             "checks s per run |",
             "|---|---|---|---|---|---|---|"]
    for obj in OBJECTS:
        for label, (optimizer, strategy) in STRATEGIES.items():
            runs = [r for r in results if r.object == obj and r.optimizer == optimizer
                    and r.strategy == strategy]
            if not runs:
                continue
            best = [max(r.y) for r in runs]
            mean, half = mean_ci(best)
            half = 0.0 if math.isnan(half) else half  # one seed: no interval to show
            low, high = mean - half, mean + half
            no_closure = sum(not any(r.closure) for r in runs)
            reached = [f for f in (first_above(r.y) for r in runs) if f is not None]
            median = (f"{statistics.median(reached):.0f} ({len(reached)}/{len(runs)})"
                      if reached else f"never (0/{len(runs)})")
            ratio = sum(r.optimizer_s for r in runs) / sum(r.simulation for r in runs)
            checks = statistics.mean(r.checks for r in runs)
            lines.append(f"| {obj} | {label} | {np.mean(best):.3f} [{low:.3f}, {high:.3f}] | "
                         f"{no_closure}/{len(runs)} | {median} | {ratio:.2f} | {checks:.1f} |")
    return "\n".join(lines)


def main() -> None:
    """Run every object x strategy x seed and print (and optionally write) the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ycb-dir", default=str(DEFAULT_YCB))
    parser.add_argument("--objects", nargs="*", default=list(OBJECTS))
    parser.add_argument("--output", type=Path, default=None)
    parser.add_argument("--raw", type=Path, default=None, help="JSON file of every run")
    args = parser.parse_args()
    jobs = [(obj, optimizer, strategy, seed, args.ycb_dir) for obj in args.objects
            for optimizer, strategy in STRATEGIES.values() for seed in range(args.seeds)]
    start = time.perf_counter()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one_run, jobs))
    elapsed = time.perf_counter() - start
    machine = (f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
               f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f} "
               f"at the end; {len(jobs)} runs in {elapsed / 60:.1f} min with "
               f"{args.workers} workers")
    text = (f"Arm mode, y_gr (w2 = 1), YCB meshes, 20 + 50 trials, seeds 0-{args.seeds - 1}. "
            f"{machine}.\n\n{table(results)}\n")
    print(text)
    if args.output is not None:
        args.output.write_text(text)
    if args.raw is not None:
        args.raw.write_text(json.dumps([asdict(r) for r in results]))


if __name__ == "__main__":
    main()
