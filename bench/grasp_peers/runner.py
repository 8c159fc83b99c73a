"""One optimization run on a benchmark problem, timed per trial, cached as JSON when complete."""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from graspbo.files import atomic_write
from peers import OptimizerEntry


@dataclass(frozen=True)
class RunResult:
    """The trials of one run: values and seconds per trial.

    ``simulation`` is the time of executing and scoring the pose; ``optimizer`` the time of
    the optimizer's ask and tell; ``wall`` the whole run including the loop's own bookkeeping;
    ``ask_at_end`` the time of one more ask after the last tell (the overhead at n = n_trials);
    ``u`` the evaluated unit-cube points.
    """

    optimizer: str
    object: str
    seed: int
    y: list[float]
    simulation: list[float]
    optimizer_seconds: list[float]
    wall: float
    ask_at_end: float
    u: list[list[float]] = field(default_factory=list)
    cached: bool = False

    @property
    def best_so_far(self) -> np.ndarray:
        """Running maximum of y."""
        return np.maximum.accumulate(np.array(self.y))

    @property
    def final_best(self) -> float:
        """Best y of the run."""
        return float(np.max(self.y))

    def first_above(self, threshold: float) -> int | None:
        """Number of trials until the first y above ``threshold`` (1-based), or None."""
        above = np.flatnonzero(np.array(self.y) > threshold)
        return int(above[0]) + 1 if above.size else None

    def seconds_until(self, trials: int) -> float:
        """Simulation plus optimizer seconds of the first ``trials`` trials."""
        return float(np.sum(self.simulation[:trials]) + np.sum(self.optimizer_seconds[:trials]))


def run_optimizer(bench_problem, entry: OptimizerEntry, seed: int, *, n_init: int,
                  n_trials: int) -> RunResult:
    """Run ``entry``'s optimizer for ``n_trials`` trials on ``bench_problem``."""
    start = time.perf_counter()
    optimizer = entry.make(bench_problem.dim, seed=seed, n_init=n_init)
    optimizer_seconds: list[float] = []
    simulation: list[float] = []
    y: list[float] = []
    points: list[list[float]] = []
    build = time.perf_counter() - start
    for _ in range(n_trials):
        t0 = time.perf_counter()
        u = optimizer.ask()
        t1 = time.perf_counter()
        point = bench_problem.evaluate_unit(u)
        t2 = time.perf_counter()
        optimizer.tell(u, point.evaluation.y)
        t3 = time.perf_counter()
        optimizer_seconds.append((t1 - t0) + (t3 - t2))
        simulation.append(t2 - t1)
        y.append(float(point.evaluation.y))
        points.append([float(v) for v in u])
    optimizer_seconds[0] += build
    wall = time.perf_counter() - start
    t0 = time.perf_counter()
    optimizer.ask()
    ask_at_end = time.perf_counter() - t0
    return RunResult(entry.key, bench_problem.object, seed, y, simulation, optimizer_seconds,
                     wall, ask_at_end, points)


def warm_up(entry: OptimizerEntry, dim: int) -> None:
    """Import and exercise ``entry``'s optimizer once (a few points of a quadratic), so the runs
    do not pay for module imports and first-call set-up."""
    optimizer = entry.make(dim, seed=0, n_init=3)
    for _ in range(5):
        u = optimizer.ask()
        optimizer.tell(u, -float(np.sum((u - 0.3) ** 2)))


class RunCache:
    """Completed runs as JSON files in one directory per campaign key."""

    def __init__(self, root: Path, key: str) -> None:
        self.directory = Path(root) / key
        self.directory.mkdir(parents=True, exist_ok=True)

    def _path(self, optimizer: str, obj: str, seed: int) -> Path:
        return self.directory / f"{obj}-{optimizer}-s{seed}.json"

    def load(self, optimizer: str, obj: str, seed: int) -> RunResult | None:
        """The stored run, or None."""
        path = self._path(optimizer, obj, seed)
        if not path.is_file():
            return None
        data = json.loads(path.read_text())
        data["cached"] = True
        return RunResult(**data)

    def save(self, result: RunResult) -> None:
        """Store a completed run (written to a temporary file, then renamed: never partial)."""
        path = self._path(result.optimizer, result.object, result.seed)
        data = asdict(result)
        data.pop("cached")
        atomic_write(path, json.dumps(data))
