"""Search strategies on the grasp objective at equal executed grasps: gated BO (graspbo's
default) against the paper's plain BO, gated random and Sobol search, and the peers TPE,
Optuna's GPSampler, CMA-ES and BoTorch gated by rejection, each with 20 + 50 executed trials.

graspbo's strategies are full ``graspbo optimize`` loops (arm mode, y_gr with w2 = 1, YCB
meshes) without the lift test. A peer (``bench/peers``) runs on the same ``GraspProblem``
through its ask/tell interface over the unit cube, with the same feasibility check by rejection
(:class:`peers.gated.RejectionGate`): a point the executor's cheap check rejects is told
y = 0 (the paper's value of an infeasible pose, so the peer learns the region is bad) and the
peer is asked again, before any physics and without spending a trial. Only executed grasps
count toward the budget; a run with 2,000 rejections gives up with the trials it has. A peer's
start-up phase (TPE's and GPSampler's start-up trials, BoTorch's Sobol design) counts told
points, rejected ones included. Executed trials are scored by ``GraspProblem.evaluate`` as in
the loop; a peer's optimizer time is its ask + tell time.

The first table gives, per object and strategy, the mean final best y with a 95 % interval
over seeds, the runs that found no force-closure grasp, the median number of executed trials
to the first y > 0.5, the rejected points per run, the optimizer's time over the simulation's
and the check seconds. The second pools objects and seeds per strategy: the mean final best y,
the paired difference graspbo BO - strategy (same object and seed) with its 95 % t interval,
and the median trials to y > 0.5.

Finished runs are appended to a JSON-lines cache (``--cache``) keyed by object, strategy,
seed, budget, a hash of the problem's code and a hash of the strategy's own code (graspbo's
``bo`` and ``optimize`` for its loops, ``bench/peers`` for a peer), so a rerun only does the
missing runs and a changed optimizer is run again (a peer's package version is not
hashed). A peer whose packages are missing (the ``compare`` extra) is skipped with a note in
the header.

``--robot`` (a built-in robot with an arm, or a robot description file; default the paper's
CLASH on the KUKA iiwa) is the robot of every run, and part of a run's cache key (a file by its
absolute path; a run cached before the robot was is the CLASH's).

Run: ``python bench/search_strategies.py --seeds 20 --workers 2 --output docs/benchmarks.md``
(``--objects`` and ``--strategies`` take comma-separated subsets; the hidden
``--budget INIT,ITER``, default ``20,50``, is for quick checks).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Collection, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from grasp_peers.machine import machine_description, versions
from grasp_peers.problems import BENCH_WEIGHTS, code_hash
from graspbo.choices import OptimizerKind, Strategy
from graspbo.experiments.results import mean_ci
from graspbo.objective import records_force_closure
from graspbo.optimize import EvaluatedPoint, GraspProblem, OptimizeConfig, run_loop
from graspbo.robots import DEFAULT_ROBOT
from graspbo.robots.catalogue import robot_key
from graspbo.store import RunStore
from graspbo.world import ENGINES, Engine, RobotSpec
from graspbo.world.spec import ENGINE_NAMES
from peers import OPTIMIZERS
from peers.gated import MAX_REJECTIONS, RejectionGate

OBJECTS = ("mustard_bottle", "ycb_mug", "chips_can", "power_drill", "lego_duplo")
REPO = Path(__file__).resolve().parents[1]
DEFAULT_YCB = REPO.parent / "shared" / "ycb"
DEFAULT_CACHE = REPO / "out" / "bench" / "search_strategies.jsonl"
#: A run's identity in the cache: object, strategy, seed, n_init, iterations, problem hash,
#: search hash, robot, engine.
RunKey = tuple[str, str, int, int, int, str, str, str, str]
#: The strategy the paired differences are taken against.
REFERENCE = "graspbo"
#: Seed of the dense search's Sobol stream (the strategies' seeds are 0..N-1).
DENSE_SEED = 12_345


@dataclass(frozen=True)
class LoopStrategy:
    """A full ``graspbo optimize`` loop of graspbo's ``optimizer`` and ``strategy``."""

    label: str
    optimizer: OptimizerKind
    strategy: Strategy

    def missing(self) -> list[str]:
        """Nothing: graspbo's loops need no extra module."""
        return []

    def code(self) -> str:
        """Hash of the code the loop searches with: graspbo's engine and loop."""
        return code_hash(("bo", "optimize"))

    def run(self, job: Job) -> BenchRun:
        """Run ``job`` with this loop."""
        return loop_run(job, self.optimizer, self.strategy)


@dataclass(frozen=True)
class PeerStrategy:
    """The peer ``peer`` (a key of ``peers.OPTIMIZERS``) gated by rejection."""

    label: str
    peer: str

    def missing(self) -> list[str]:
        """The modules the peer needs that are not installed."""
        return OPTIMIZERS[self.peer].missing()

    def code(self) -> str:
        """Hash of the code the peer searches with: the peers' wrappers and gate."""
        return code_hash(("peers",), REPO / "bench")

    def run(self, job: Job) -> BenchRun:
        """Run ``job`` with this peer."""
        return peer_run(job, self.peer)


STRATEGIES: dict[str, LoopStrategy | PeerStrategy] = {
    "graspbo": LoopStrategy("graspbo BO (gated, surface prior)", "bo", "graspbo"),
    "paper": LoopStrategy("paper BO (infeasible poses cost trials)", "bo", "paper"),
    "random": LoopStrategy("random search, gated", "random", "graspbo"),
    "sobol": LoopStrategy("Sobol search, gated", "sobol", "graspbo"),
    "tpe": PeerStrategy("TPE (Optuna), gated by rejection", "tpe"),
    "optuna-gp": PeerStrategy("GPSampler (Optuna), gated by rejection", "optuna-gp"),
    "cmaes": PeerStrategy("CMA-ES (cma), gated by rejection", "cma-es"),
    "botorch": PeerStrategy("BoTorch GP + LogEI, gated by rejection", "botorch"),
}
#: The limit: a long gated Sobol search of one seed, whose best is each run's reference.
DENSE = LoopStrategy("dense limit: gated Sobol search", "sobol", "graspbo")


@dataclass(frozen=True)
class Job:
    """One run to do: object, strategy key, seed, budget, meshes, the hashes of the problem's
    and the strategy's code, the robot and the physics engine."""

    object: str
    strategy: str
    seed: int
    n_init: int
    iterations: int
    ycb_dir: str
    problem: str
    search: str
    robot: str = DEFAULT_ROBOT
    engine: Engine = "pybullet"

    @property
    def key(self) -> RunKey:
        """What identifies the run in the cache."""
        return (self.object, self.strategy, self.seed, self.n_init, self.iterations,
                self.problem, self.search, self.robot, self.engine)

    @property
    def n_trials(self) -> int:
        """The executed trials of the budget."""
        return self.n_init + self.iterations

    def config(self, optimizer: OptimizerKind = "bo",
               strategy: Strategy = "graspbo") -> OptimizeConfig:
        """The run's settings (the optimizer fields matter to graspbo's loops only), scored
        with :data:`BENCH_WEIGHTS` whatever the strategy's default weights."""
        return OptimizeConfig(object=self.object, mode="arm", seed=self.seed, robot=self.robot,
                              engine=self.engine, cross_check=False,
                              n_init=self.n_init, iterations=self.iterations,
                              optimizer=optimizer, strategy=strategy, weights=BENCH_WEIGHTS,
                              ycb_dir=self.ycb_dir, lift_best=False)


@dataclass(frozen=True)
class BenchRun:
    """One finished run: its executed trials' values and closures, where its time went
    (seconds), for a peer its rejected points and whether it gave up, the hash of the
    strategy's code (empty in a cache written before it was recorded: such a run is redone),
    the robot and the engine (the CLASH and PyBullet in a cache written before they were
    recorded)."""

    object: str
    strategy: str
    seed: int
    n_init: int
    iterations: int
    problem: str
    y: list[float]
    closure: list[bool]
    simulation: float
    optimizer_s: float
    checks: float
    wall: float
    rejected: int | None = None
    gave_up: bool = False
    search: str = ""
    robot: str = DEFAULT_ROBOT
    engine: Engine = "pybullet"

    @property
    def key(self) -> RunKey:
        """What identifies the run in the cache (as :attr:`Job.key`)."""
        return (self.object, self.strategy, self.seed, self.n_init, self.iterations,
                self.problem, self.search, self.robot, self.engine)

    @property
    def best(self) -> float:
        """Best executed y (0 when the run executed nothing)."""
        return max(self.y, default=0.0)


def loop_run(job: Job, optimizer: OptimizerKind, strategy: Strategy) -> BenchRun:
    """A full ``graspbo optimize`` loop of ``job`` with graspbo's optimizer and strategy."""
    with tempfile.TemporaryDirectory() as directory, \
            RunStore(Path(directory) / "runs.db") as store, \
            GraspProblem(job.config(optimizer, strategy)) as problem:
        start = time.perf_counter()
        trials = run_loop(problem, store, "bench").trials
        wall = time.perf_counter() - start
    return BenchRun(
        **_identity(job), y=[t.y for t in trials],
        closure=[records_force_closure(t.components) for t in trials],
        simulation=sum(t.timings["simulation"] for t in trials),
        optimizer_s=sum(t.timings["optimizer"] for t in trials),
        checks=sum(t.timings.get("checks", 0.0) for t in trials), wall=wall,
    )


def gated_trials(problem: GraspProblem, gate: RejectionGate, n_trials: int
                 ) -> list[EvaluatedPoint]:
    """Up to ``n_trials`` executed points of the gated peer (fewer when it gives up)."""
    space = problem.pose_space.space
    points: list[EvaluatedPoint] = []
    while len(points) < n_trials:
        u = gate.ask()
        if u is None:
            break
        point = problem.evaluate(space.from_unit(u))
        gate.tell(u, point.evaluation.y)
        points.append(point)
    return points


def peer_run(job: Job, peer: str) -> BenchRun:
    """The peer ``peer`` on ``job``'s grasp problem, gated by rejection."""
    with GraspProblem(job.config()) as problem:
        space = problem.pose_space.space
        start = time.perf_counter()
        optimizer = OPTIMIZERS[peer].make(space.dim, seed=job.seed, n_init=job.n_init)
        gate = RejectionGate(optimizer,
                             lambda u: bool(problem.feasible(space.from_unit(u)[None, :])[0]))
        points = gated_trials(problem, gate, job.n_trials)
        wall = time.perf_counter() - start
    return BenchRun(
        **_identity(job), y=[p.evaluation.y for p in points],
        closure=[records_force_closure(p.evaluation.as_dict()) for p in points],
        simulation=sum(p.seconds for p in points), optimizer_s=gate.optimizer_seconds,
        checks=problem.check_seconds, wall=wall, rejected=gate.rejected,
        gave_up=len(points) < job.n_trials,
    )


def _identity(job: Job) -> dict[str, Any]:
    """The fields a run shares with its job."""
    fields = asdict(job)
    fields.pop("ycb_dir")
    return fields


def one_run(job: Job) -> BenchRun:
    """Run ``job`` with its strategy (in a worker process)."""
    return (DENSE if job.strategy == "dense" else STRATEGIES[job.strategy]).run(job)


class RunCache:
    """Finished runs, one JSON object a line, appended as each run ends.

    A line cut short by an interrupted write is ignored (that run is redone).
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    def load(self) -> dict[RunKey, BenchRun]:
        """Every readable run by its key (a later line replaces an earlier one)."""
        if not self.path.is_file():
            return {}
        runs = {}
        for line in self.path.read_text().splitlines():
            try:
                run = BenchRun(**json.loads(line))
            except json.JSONDecodeError:
                continue
            runs[run.key] = run
        return runs

    def append(self, run: BenchRun) -> None:
        """Add a finished run on a line of its own (after a line cut short, a new one)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        start = "" if self._ends_with_newline() else "\n"
        with self.path.open("a") as file:
            file.write(start + json.dumps(asdict(run)) + "\n")

    def _ends_with_newline(self) -> bool:
        """Whether the file is empty or absent, or its last line is complete."""
        if not self.path.is_file() or self.path.stat().st_size == 0:
            return True
        with self.path.open("rb") as file:
            file.seek(-1, os.SEEK_END)
            return file.read(1) == b"\n"


def first_above(y: list[float], threshold: float = 0.5) -> int | None:
    """Executed trials until the first y above ``threshold`` (1-based)."""
    hits = np.flatnonzero(np.array(y) > threshold)
    return int(hits[0]) + 1 if hits.size else None


def median_first(runs: list[BenchRun]) -> str:
    """Median executed trials to the first y > 0.5 over the runs reaching it, with their count."""
    reached = [f for f in (first_above(r.y) for r in runs) if f is not None]
    if not reached:
        return f"never (0/{len(runs)})"
    return f"{statistics.median(reached):.0f} ({len(reached)}/{len(runs)})"


def median_all(runs: list[BenchRun]) -> str:
    """Median executed trials to the first y > 0.5 over every run, a run that never got there
    counting as later than any that did ("never" when half or more never did)."""
    firsts = sorted(f for f in (first_above(r.y) for r in runs) if f is not None)
    never = len(runs) - len(firsts)
    ordered = [float(f) for f in firsts] + [math.inf] * never
    middle = statistics.median(ordered) if ordered else math.inf
    return "never" if math.isinf(middle) else f"{middle:.0f}"


def interval_text(values: list[float], sign: str = "") -> str:
    """``"0.512 [0.401, 0.623]"``: the mean and its 95 % t interval (none for one value)."""
    mean, half = mean_ci(values)
    if math.isnan(half):
        return f"{mean:{sign}.3f} (n = 1)"
    return f"{mean:{sign}.3f} [{mean - half:.3f}, {mean + half:.3f}]"


def rejections_text(runs: list[BenchRun]) -> str:
    """Mean rejected points per run and the runs that gave up (a dash for graspbo's loops)."""
    counts = [r.rejected for r in runs if r.rejected is not None]
    if not counts:
        return "–"
    return f"{statistics.mean(counts):.0f} ({sum(r.gave_up for r in runs)}/{len(runs)})"


def percent_of_limit(run: BenchRun, limits: dict[str, float]) -> float:
    """The run's final best as a percentage of its object's dense limit (NaN without one)."""
    limit = limits.get(run.object, 0.0)
    return 100.0 * run.best / limit if limit > 0.0 else math.nan


def percent_text(runs: list[BenchRun], limits: dict[str, float]) -> str:
    """Mean % of the dense limit with its 95 % interval (a dash without a limit)."""
    values = [percent_of_limit(r, limits) for r in runs]
    if any(math.isnan(v) for v in values):
        return "–"
    mean, half = mean_ci(values)
    if math.isnan(half):
        return f"{mean:.0f} %"
    return f"{mean:.0f} % [{mean - half:.0f}, {mean + half:.0f}]"


def object_table(results: list[BenchRun], objects: Iterable[str],
                 strategies: Iterable[str], limits: dict[str, float]) -> str:
    """The markdown table of every object and strategy."""
    lines = ["| object | strategy | final best y, mean [95 % CI] | % of the dense limit | runs "
             "without force closure | median trials to y > 0.5 (runs reaching it) | rejected "
             "points per run (runs giving up) | optimizer / simulation | checks s per run |",
             "|---|---|---|---|---|---|---|---|---|"]
    for obj in objects:
        for key in strategies:
            runs = [r for r in results if r.object == obj and r.strategy == key]
            if not runs:
                continue
            no_closure = sum(not any(r.closure) for r in runs)
            ratio = sum(r.optimizer_s for r in runs) / sum(r.simulation for r in runs)
            checks = statistics.mean(r.checks for r in runs)
            lines.append(f"| {obj} | {STRATEGIES[key].label} | "
                         f"{interval_text([r.best for r in runs])} | "
                         f"{percent_text(runs, limits)} | {no_closure}/{len(runs)} | "
                         f"{median_first(runs)} | {rejections_text(runs)} | {ratio:.2f} | "
                         f"{checks:.1f} |")
    return "\n".join(lines)


def paired_differences(results: list[BenchRun], key: str,
                       limits: dict[str, float] | None = None) -> list[float]:
    """Final best y of graspbo BO minus that of ``key``, per object and seed both ran (in
    points of % of the dense limit with ``limits``)."""
    def value(run: BenchRun) -> float:
        return run.best if limits is None else percent_of_limit(run, limits)

    reference = {(r.object, r.seed): value(r) for r in results if r.strategy == REFERENCE}
    return [reference[(r.object, r.seed)] - value(r) for r in results
            if r.strategy == key and (r.object, r.seed) in reference]


def pooled_table(results: list[BenchRun], strategies: Iterable[str],
                 limits: dict[str, float]) -> str:
    """The markdown table of every strategy pooled over objects and seeds."""
    with_limits = all(r.object in limits for r in results)
    lines = ["| strategy | runs | final best y, mean [95 % CI] | graspbo BO - strategy, paired "
             "mean [95 % CI] | % of the dense limit | graspbo BO - strategy, % points "
             "[95 % CI] | pairs | median trials to y > 0.5 (runs reaching it) | median "
             "trials to y > 0.5, all runs |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key in strategies:
        runs = [r for r in results if r.strategy == key]
        if not runs:
            continue
        differences = [] if key == REFERENCE else paired_differences(results, key)
        paired = interval_text(differences, "+") if differences else "–"
        points = "–"
        if differences and with_limits:
            mean, half = mean_ci(paired_differences(results, key, limits))
            points = f"{mean:+.1f} [{mean - half:.1f}, {mean + half:.1f}]"
        lines.append(f"| {STRATEGIES[key].label} | {len(runs)} | "
                     f"{interval_text([r.best for r in runs])} | {paired} | "
                     f"{percent_text(runs, limits) if with_limits else '–'} | {points} | "
                     f"{len(differences) or '–'} | {median_first(runs)} | "
                     f"{median_all(runs)} |")
    return "\n".join(lines)


def limit_table(dense: list[BenchRun], results: list[BenchRun]) -> str:
    """The markdown table of each object's dense limit and the best any run found."""
    lines = ["| object | executed feasible poses | the limit: best y | share with y > 0 "
             "| share in force closure | best of any run (strategy) |",
             "|---|---|---|---|---|---|"]
    for run in dense:
        others = [r for r in results if r.object == run.object]
        best = max(others, key=lambda r: r.best, default=None)
        best_text = "–" if best is None else \
            f"{best.best:.3f} ({STRATEGIES[best.strategy].label}, seed {best.seed})"
        lines.append(f"| {run.object} | {len(run.y)} | {run.best:.3f} | "
                     f"{np.mean(np.array(run.y) > 0):.1%} | {np.mean(run.closure):.1%} | "
                     f"{best_text} |")
    return "\n".join(lines)


def run_missing(jobs: list[Job], cache: RunCache, workers: int) -> None:
    """Run the jobs in ``workers`` processes, caching each run as it finishes."""
    with ProcessPoolExecutor(workers) as pool:
        futures = {pool.submit(one_run, job): job for job in jobs}
        for done, future in enumerate(as_completed(futures), start=1):
            run = future.result()
            cache.append(run)
            print(f"[{done}/{len(jobs)}] {run.object} {run.strategy} seed {run.seed}: best "
                  f"{run.best:.3f}, {len(run.y)} trials, {run.wall:.0f} s", file=sys.stderr)


def skipped_note(skipped: list[str]) -> str:
    """The header's note of the requested peers that could not run."""
    if not skipped:
        return ""
    names = "; ".join(f"{STRATEGIES[key].label} (needs {', '.join(STRATEGIES[key].missing())})"
                      for key in skipped)
    return f" **Skipped, not installed (`pip install graspbo[compare]`): {names}.**"


def header(args: argparse.Namespace, skipped: list[str], ran: int, total: int,
           minutes: float) -> str:
    """The paragraph above the tables: setting, gating rule, skipped peers, machine."""
    n_init, iterations = args.budget
    packages = ", ".join(f"{name} {version}" for name, version in versions().items())
    setting = "Arm mode" if args.robot == DEFAULT_ROBOT else f"Robot {args.robot}, arm mode"
    if args.engine != "pybullet":
        setting += f", {ENGINE_NAMES[args.engine]}"
    return (f"{setting}, y_gr (w2 = 1), YCB meshes, {n_init} + {iterations} executed trials, "
            f"seeds 0-{args.seeds - 1}. Peers are gated by rejection: a point the cheap "
            "feasibility check rejects is told y = 0 and the peer asked again, without a "
            f"trial; a run gives up after {MAX_REJECTIONS} rejections. A peer's optimizer time "
            f"is its ask + tell time.{skipped_note(skipped)} {machine_description()}; "
            f"{packages}; {total} runs: {ran} run now in {minutes:.1f} min (--workers "
            f"{args.workers}), {total - ran} from the cache.")


def problem_key() -> str:
    """The problem's part of a run's cache key: the hash of the code that computes the values
    and the weights they are scored with (a run cached under other weights is redone)."""
    return f"{code_hash()}-w{','.join(f'{w:g}' for w in BENCH_WEIGHTS)}"


def comma_list(text: str, allowed: Collection[str] = ()) -> list[str]:
    """The entries of a comma-separated option (checked against ``allowed`` unless empty)."""
    items = [item for item in text.split(",") if item]
    unknown = [item for item in items if allowed and item not in allowed]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown {', '.join(unknown)}; choose from "
                                         f"{', '.join(allowed)}")
    return items


def budget(text: str) -> tuple[int, int]:
    """``"INIT,ITER"`` as two integers."""
    n_init, iterations = (int(v) for v in text.split(","))
    return n_init, iterations


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(description="Grasp search strategies and peers gated by "
                                     "rejection, at equal executed grasps.")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ycb-dir", default=str(DEFAULT_YCB))
    parser.add_argument("--objects", type=comma_list, default=list(OBJECTS),
                        help=f"comma-separated (default {','.join(OBJECTS)})")
    parser.add_argument("--strategies", type=lambda t: comma_list(t, STRATEGIES),
                        default=list(STRATEGIES),
                        help=f"comma-separated subset of {','.join(STRATEGIES)} (default all)")
    parser.add_argument("--output", type=Path, default=None)
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE,
                        help="JSON-lines file of finished runs (default out/bench/...)")
    parser.add_argument("--budget", type=budget, default=(20, 50), help=argparse.SUPPRESS)
    parser.add_argument("--dense", type=int, default=2048,
                        help="executed poses of the dense limit per object (0: none)")
    parser.add_argument("--robot", default=DEFAULT_ROBOT,
                        help="a built-in robot with an arm (graspbo robots list) or a robot "
                             f"description file (default {DEFAULT_ROBOT})")
    parser.add_argument("--engine", choices=ENGINES, default="pybullet",
                        help="the physics engine of every run (default pybullet)")
    args = parser.parse_args(argv)
    try:
        RobotSpec(name=args.robot, mount="free")
    except ValueError as error:
        parser.error(str(error))
    try:
        RobotSpec(name=args.robot, mount="arm")
    except ValueError:
        parser.error(f"robot {args.robot!r} has no arm, and every run of this benchmark is on "
                     "the arm")
    args.robot = robot_key(args.robot)  # a file by its absolute path: one cache key anywhere
    return args


def main(argv: list[str] | None = None) -> None:
    """Run the missing object x strategy x seed runs and print (and optionally write) the
    tables."""
    args = parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    skipped = [key for key in args.strategies if STRATEGIES[key].missing()]
    strategies = [key for key in args.strategies if key not in skipped]
    problem = problem_key()
    search = {key: STRATEGIES[key].code() for key in strategies}
    n_init, iterations = args.budget
    jobs = [Job(obj, key, seed, n_init, iterations, args.ycb_dir, problem, search[key],
                args.robot, args.engine)
            for obj in args.objects for key in strategies for seed in range(args.seeds)]
    dense_search = DENSE.code()
    dense_jobs = [Job(obj, "dense", DENSE_SEED, args.budget[0], args.dense - args.budget[0],
                      args.ycb_dir, problem, dense_search, args.robot, args.engine)
                  for obj in args.objects] if args.dense else []
    cache = RunCache(args.cache)
    done = cache.load()
    # the long dense runs first, so the pool does not wait on them at the end
    todo = [job for job in dense_jobs + jobs if job.key not in done]
    start = time.perf_counter()
    if todo:
        run_missing(todo, cache, args.workers)
    minutes = (time.perf_counter() - start) / 60
    finished = cache.load()
    results = [finished[job.key] for job in jobs]
    dense = [finished[job.key] for job in dense_jobs]
    limits = {run.object: run.best for run in dense}
    text = ("# Benchmark: the grasp search against its peers, at equal executed grasps\n\n"
            f"Generated by `make bench` (`bench/search_strategies.py`). "
            f"{header(args, skipped, len(todo), len(jobs) + len(dense_jobs), minutes)}\n\n"
            f"{object_table(results, args.objects, strategies, limits)}\n\n"
            f"Pooled over objects and seeds:\n\n{pooled_table(results, strategies, limits)}\n")
    if dense:
        text += (f"\nThe dense limit: a gated Sobol search of {args.dense} executed feasible "
                 f"poses per object (seed {DENSE_SEED}); a run may exceed it.\n\n"
                 f"{limit_table(dense, results)}\n")
    print(text)
    if args.output is not None:
        args.output.write_text(text)


if __name__ == "__main__":
    main()
