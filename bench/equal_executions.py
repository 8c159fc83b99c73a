"""Searches compared at equal executions: every executed grasp counts, the check's lifts too.

On a robot every trial, every lift of the robustness check and the final lift test is a grasp
made. For an execution budget ``N`` and a check of ``attempts`` perturbed lifts of each of the
``CANDIDATES`` best distinct force-closure grasps, a run may make
``N - CANDIDATES * attempts - 1`` trials (the 1: the lift test of the answer); with no check
(``attempts`` 0) all ``N`` executions are trials and the answer is the best-y trial.

Every strategy (graspbo's gated BO, gated random and Sobol search, and the peers TPE, Optuna's
GPSampler, CMA-ES and BoTorch gated by rejection, as in ``bench/search_strategies.py``) runs
once per object and seed, in arm mode with the search's default objective (y_gr with
:data:`graspbo.grasp.LIFT_WEIGHTS`, the weights ``graspbo optimize`` uses), for the largest
number of trials any budget and check allows. A run of fewer trials is that run's prefix (none
of these searches depends on its budget), so for every budget in :data:`BUDGETS` and every check
size in :data:`ATTEMPTS` the run's answer is made from its prefix: the best-y trial without a
check, else the check's answer (:func:`graspbo.optimize.robustness.candidates` and the same rule
as :func:`~graspbo.optimize.robustness.check_robustness`: a pose that starts clear of the object
first, then most lifts, then the higher y) over check attempts ``1..attempts``. A lift depends
only on its pose and attempt, so each ``(trial, attempt)`` is lifted once per run and shared
by the checks that need it.

Each answer is then lifted in 5 fresh perturbed placements (attempts 101-105, which no check
sees): its lift rate is the score. The tables give, per budget, check size and strategy, the
pooled fresh lift rate with its exact 95 % interval and the paired difference graspbo minus
each peer (per object and seed, t interval), and the check sizes' effect on graspbo
(:data:`graspbo.optimize.budget.CHECK_SHARE` is chosen from it).

With ``--robust-limit``, each object's robust limit is measured too: a gated Sobol search of
``--dense`` executed poses (seed 12345), its ``--limit-poses`` best distinct force-closure
poses each lifted in 20 fresh perturbed placements (attempts 101-120); the limit is the best
such lift rate.

Finished runs are appended to a JSON-lines file (``--runs``), so a stopped bench resumes with
the runs it lacks. ``--tables-from FILE`` prints the tables of a runs file and runs nothing.

Run: ``python bench/equal_executions.py --seeds 10 --workers 2 --output
docs/bench_executions.md`` (``--objects``, ``--strategies`` take comma-separated subsets;
``--unseen`` adds the objects of the rule in :data:`UNSEEN_RULE`; ``--objects ""
--unseen`` runs them alone).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from collections.abc import Iterable
from concurrent.futures import Future, ProcessPoolExecutor, as_completed, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path

import pybullet_data

from graspbo.choices import OptimizerKind
from graspbo.experiments.results import mean_ci
from graspbo.objective import records_force_closure
from graspbo.objective.frames import pose_from_dict, pose_to_dict
from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
from graspbo.optimize.budget import CANDIDATES, CHECK_SHARE, check_attempts
from graspbo.optimize.robustness import (
    CandidateRobustness,
    candidates,
    choose_answer,
    colliding_links,
    perturbed_world,
)
from graspbo.store import RunStore, TrialRecord
from peers import OPTIMIZERS
from peers.gated import RejectionGate
from robust_answers import DEFAULT_YCB, exact

OBJECTS = ("mustard_bottle", "ycb_mug", "chips_can", "power_drill", "lego_duplo")
#: How the unseen objects are chosen, written down before any of them was run.
UNSEEN_RULE = ("pybullet_data's procedurally generated objects random_urdfs/000 to 007 (the "
               "first eight in numeric order, none skipped), each its URDF file as a user "
               "would pass it")
UNSEEN = tuple(str(Path(pybullet_data.getDataPath()) / "random_urdfs" / f"{i:03d}"
                   / f"{i:03d}.urdf") for i in range(8))
#: Execution budgets compared.
BUDGETS = (70, 100)
#: Check sizes compared: perturbed lifts per candidate (0: no check, the best-y trial).
ATTEMPTS = (0, 1, 2, 3, 4, 5)
#: Fresh placements each answer is scored in, and the robust limit's.
FRESH = range(101, 106)
LIMIT_FRESH = range(101, 121)
REPO = Path(__file__).resolve().parents[1]
DEFAULT_RUNS = REPO / "out" / "bench" / "equal_executions.jsonl"
#: The strategies: a graspbo loop (its optimizer) or a peer (its key in ``peers.OPTIMIZERS``).
STRATEGIES: dict[str, tuple[str, str]] = {
    "graspbo": ("graspbo BO (gated, surface prior)", "loop:bo"),
    "random": ("random search, gated", "loop:random"),
    "sobol": ("Sobol search, gated", "loop:sobol"),
    "tpe": ("TPE (Optuna), gated", "peer:tpe"),
    "optuna-gp": ("GPSampler (Optuna), gated", "peer:optuna-gp"),
    "cmaes": ("CMA-ES (cma), gated", "peer:cma-es"),
    "botorch": ("BoTorch GP + LogEI, gated", "peer:botorch"),
}
#: graspbo's optimizer of each loop strategy (a peer's problem is built with "bo", unused).
LOOPS: dict[str, OptimizerKind] = {"loop:bo": "bo", "loop:random": "random",
                                   "loop:sobol": "sobol"}
REFERENCE = "graspbo"
DENSE_SEED = 12_345


@dataclass(frozen=True)
class Job:
    """One search: object, strategy, seed, meshes."""

    object: str
    strategy: str
    seed: int
    ycb_dir: str

    def config(self, trials: int) -> OptimizeConfig:
        """The search's settings: arm mode, the default objective, ``trials`` trials."""
        return OptimizeConfig(object=self.object, mode="arm", seed=self.seed,
                              n_init=min(20, trials), iterations=max(0, trials - 20),
                              optimizer=LOOPS.get(STRATEGIES[self.strategy][1], "bo"),
                              ycb_dir=self.ycb_dir, lift_best=False, cross_check=False)


@dataclass(frozen=True)
class Answer:
    """One budget's and check size's answer of a run."""

    budget: int
    attempts: int
    trials: int
    trial: int | None
    y: float
    check_lifts: int
    fresh_lifts: int


@dataclass
class RunResult:
    """A run's answers at every budget and check size, with its costs."""

    object: str
    strategy: str
    seed: int
    closure: bool
    answers: list[Answer]
    seconds: float
    lifts_made: int
    best_y: dict[str, float] = field(default_factory=dict)

    def answer(self, budget: int, attempts: int) -> Answer:
        """The answer of ``budget`` executions with a check of ``attempts`` lifts a
        candidate."""
        return next(a for a in self.answers if (a.budget, a.attempts) == (budget, attempts))


def trials_of(budget: int, attempts: int) -> int:
    """Trials a run of ``budget`` executions makes beside a check of ``attempts`` lifts of
    each candidate and the final lift test (no check: every execution is a trial)."""
    return budget if attempts == 0 else budget - CANDIDATES * attempts - 1


def search(problem: GraspProblem, job: Job, n_trials: int) -> list[TrialRecord]:
    """``n_trials`` trials of ``job``'s strategy (fewer when a peer gives up)."""
    kind, name = STRATEGIES[job.strategy][1].split(":")
    if kind == "loop":
        with tempfile.TemporaryDirectory() as directory, \
                RunStore(Path(directory) / "runs.db") as store:
            return run_loop(problem, store, "bench").trials
    space = problem.pose_space.space
    optimizer = OPTIMIZERS[name].make(space.dim, seed=job.seed, n_init=20)
    gate = RejectionGate(optimizer,
                         lambda u: bool(problem.feasible(space.from_unit(u)[None, :])[0]))
    trials: list[TrialRecord] = []
    while len(trials) < n_trials:
        u = gate.ask()
        if u is None:
            break
        x = space.from_unit(u)
        point = problem.evaluate(x)
        gate.tell(u, point.evaluation.y)
        trials.append(TrialRecord(index=len(trials), phase="bo", x=tuple(float(v) for v in x),
                                  y=point.evaluation.y, components=point.evaluation.as_dict(),
                                  pose=pose_to_dict(point.pose)))
    return trials


class Lifts:
    """Perturbed lifts of a run's trials, each ``(trial, attempt)`` made once."""

    def __init__(self, problem: GraspProblem) -> None:
        self.world, _ = perturbed_world(problem)
        self.done: dict[tuple[int, int], bool] = {}

    def lifted(self, trial: TrialRecord, attempt: int) -> bool:
        """Whether ``trial`` lifts in the perturbed placement ``attempt``."""
        key = (trial.index, attempt)
        if key not in self.done:
            assert trial.pose is not None
            self.done[key] = self.world.lift(pose_from_dict(trial.pose),
                                             attempt=attempt).success
        return self.done[key]

    def count(self, trial: TrialRecord, attempts: Iterable[int]) -> int:
        """Lifts of ``trial`` in the placements ``attempts``."""
        return sum(self.lifted(trial, a) for a in attempts)


def checked_answer(problem: GraspProblem, lifts: Lifts, trials: list[TrialRecord],
                   attempts: int) -> tuple[TrialRecord | None, int]:
    """The answer of ``trials`` and its check lifts: the best-y trial without a check, else
    the check's answer (:func:`~graspbo.optimize.robustness.choose_answer`) over its lifts in
    attempts ``1..attempts``."""
    if not trials:
        return None, 0
    if attempts == 0:
        return max(trials, key=lambda t: (t.y, -t.index)), 0
    chosen = candidates(problem, trials, CANDIDATES)
    if not chosen:
        return max(trials, key=lambda t: (t.y, -t.index)), 0
    results = [CandidateRobustness(t.index, t.y, lifts.count(t, range(1, attempts + 1)),
                                   attempts, colliding_links=colliding_links(t.components))
               for t in chosen]
    best = choose_answer(results)
    assert best is not None
    return next(t for t in chosen if t.index == best.trial), best.lifts


def one_run(job: Job) -> RunResult:
    """Search once, then make and score every budget's and check size's answer."""
    start = time.perf_counter()
    n_trials = max(trials_of(b, a) for b in BUDGETS for a in ATTEMPTS)
    with GraspProblem(job.config(n_trials)) as problem:
        trials = search(problem, job, n_trials)
        lifts = Lifts(problem)
        answers = []
        for budget in BUDGETS:
            for attempts in ATTEMPTS:
                made = trials_of(budget, attempts)
                answer, check = checked_answer(problem, lifts, trials[:made], attempts)
                fresh = 0 if answer is None or answer.pose is None else lifts.count(answer,
                                                                                   FRESH)
                answers.append(Answer(budget, attempts, made,
                                      None if answer is None else answer.index,
                                      0.0 if answer is None else answer.y, check, fresh))
        closure = any(records_force_closure(t.components) for t in trials)
        best_y = {str(b): max((t.y for t in trials[:b]), default=0.0) for b in BUDGETS}
    return RunResult(job.object, job.strategy, job.seed, closure, answers,
                     time.perf_counter() - start, len(lifts.done), best_y)


@dataclass(frozen=True)
class Limit:
    """An object's robust limit: the best fresh lift rate among a dense search's top poses."""

    object: str
    poses: int
    lifts: list[int]
    placements: int
    dense_best_y: float
    seconds: float

    @property
    def rate(self) -> float:
        """The best lift rate."""
        return max(self.lifts, default=0) / self.placements


def robust_limit(obj: str, ycb_dir: str, dense: int, poses: int) -> Limit:
    """Lift the ``poses`` best distinct force-closure poses of a gated Sobol search of
    ``dense`` executed trials in :data:`LIMIT_FRESH` placements each."""
    start = time.perf_counter()
    job = Job(obj, "sobol", DENSE_SEED, ycb_dir)
    with GraspProblem(job.config(dense)) as problem:
        trials = search(problem, job, dense)
        lifts = Lifts(problem)
        top = candidates(problem, trials, poses)
        counts = [lifts.count(t, LIMIT_FRESH) for t in top]
    return Limit(obj, len(top), counts, len(LIMIT_FRESH), max(t.y for t in trials),
                 time.perf_counter() - start)


def label(obj: str) -> str:
    """An object's short name (a file's stem)."""
    return Path(obj).stem if obj.endswith(".urdf") else obj


def paired(results: list[RunResult], key: str, budget: int, attempts: int,
           reference_attempts: int) -> str:
    """graspbo's answer (check of ``reference_attempts``) minus ``key``'s (check of
    ``attempts``) fresh lift rate, paired by object and seed, mean and 95 % t interval."""
    ref = {(r.object, r.seed): r.answer(budget, reference_attempts).fresh_lifts
           for r in results if r.strategy == REFERENCE}
    diffs = [(ref[(r.object, r.seed)] - r.answer(budget, attempts).fresh_lifts) / len(FRESH)
             for r in results if r.strategy == key and (r.object, r.seed) in ref]
    if len(diffs) < 2:
        return "–"
    mean, half = mean_ci(diffs)
    return f"{100 * mean:+.0f} [{100 * (mean - half):+.0f}, {100 * (mean + half):+.0f}]"


def split_table(results: list[RunResult]) -> str:
    """graspbo's fresh lift rate per budget and check size (the split's measurement)."""
    mine = [r for r in results if r.strategy == REFERENCE]
    lines = ["| executions | check (candidates x lifts) | trials | answer lifts in fresh "
             "placements | minus no check, paired points [95 % CI] |", "|---|---|---|---|---|"]
    for budget in BUDGETS:
        for attempts in ATTEMPTS:
            lifted = sum(r.answer(budget, attempts).fresh_lifts for r in mine)
            diffs = [(r.answer(budget, attempts).fresh_lifts - r.answer(budget, 0).fresh_lifts)
                     / len(FRESH) for r in mine]
            mean, half = mean_ci(diffs) if len(diffs) > 1 else (0.0, float("nan"))
            check = "none (best-y trial)" if attempts == 0 else f"{CANDIDATES} x {attempts}"
            gain = "–" if attempts == 0 else (f"{100 * mean:+.0f} [{100 * (mean - half):+.0f}, "
                                              f"{100 * (mean + half):+.0f}]")
            lines.append(f"| {budget} | {check} | {trials_of(budget, attempts)} | "
                         f"{exact(lifted, len(FRESH) * len(mine))} | {gain} |")
    return "\n".join(lines)


#: Check shares the split is chosen from (each buys at most ``max(ATTEMPTS)`` lifts a candidate
#: at every budget).
SHARES = (0.0, 0.05, 0.1, 0.15, 0.2, 0.25)


def share_table(results: list[RunResult]) -> tuple[str, float]:
    """graspbo's pooled fresh lift rate per check share (its attempts at every budget), and
    the share lifting most often (ties: the smaller share, more trials)."""
    mine = [r for r in results if r.strategy == REFERENCE]
    lines = ["| check share | lifts a candidate at " + ", ".join(map(str, BUDGETS))
             + " executions | answers' fresh lifts, both budgets pooled |", "|---|---|---|"]
    scores = {}
    for share in SHARES:
        attempts = [check_attempts(b, share) for b in BUDGETS]
        lifted = sum(r.answer(b, a).fresh_lifts for r in mine
                     for b, a in zip(BUDGETS, attempts, strict=True))
        scores[share] = lifted
        lines.append(f"| {share:.0%} | {', '.join(map(str, attempts))} | "
                     f"{exact(lifted, len(FRESH) * len(mine) * len(BUDGETS))} |")
    chosen = max(SHARES, key=lambda share: (scores[share], -share))
    return "\n".join(lines), chosen


def comparison_table(results: list[RunResult], strategies: Iterable[str]) -> str:
    """Per budget and strategy: runs in force closure, mean best y, the fresh lift rates of
    the best-y trial and of the checked answer, graspbo's paired lead over each."""
    lines = ["| executions | strategy | runs | runs without force closure | best y, mean "
             "[95 % CI] | best-y trial lifts (no check) | checked answer lifts | graspbo - "
             "best-y, points | graspbo - checked, points |", "|---|---|---|---|---|---|---|---|"
             "---|"]
    for budget in BUDGETS:
        attempts = check_attempts(budget)
        for key in strategies:
            runs = [r for r in results if r.strategy == key]
            if not runs:
                continue
            n = len(FRESH) * len(runs)
            mean, half = mean_ci([r.best_y[str(budget)] for r in runs])
            best = sum(r.answer(budget, 0).fresh_lifts for r in runs)
            checked = sum(r.answer(budget, attempts).fresh_lifts for r in runs)
            lead = ("–", "–") if key == REFERENCE else (
                paired(results, key, budget, 0, attempts),
                paired(results, key, budget, attempts, attempts))
            lines.append(f"| {budget} | {STRATEGIES[key][0]} | {len(runs)} | "
                         f"{sum(not r.closure for r in runs)} | {mean:.3f} ± {half:.3f} | "
                         f"{exact(best, n)} | {exact(checked, n)} | {lead[0]} | {lead[1]} |")
    return "\n".join(lines)


def limit_table(results: list[RunResult], limits: list[Limit]) -> str:
    """Per object: the robust limit and each strategy's checked answer's lift rate at the
    largest budget."""
    budget = max(BUDGETS)
    attempts = check_attempts(budget)
    keys = [k for k in STRATEGIES if any(r.strategy == k for r in results)]
    lines = ["| object | robust limit (best of N poses, 20 placements each) | "
             + " | ".join(STRATEGIES[k][0] for k in keys) + " |",
             "|---|---|" + "---|" * len(keys)]
    for limit in limits:
        cells = []
        for key in keys:
            runs = [r for r in results if r.strategy == key and r.object == limit.object]
            lifted = sum(r.answer(budget, attempts).fresh_lifts for r in runs)
            total = len(FRESH) * len(runs)
            cells.append(f"{lifted / total:.0%}" if total else "–")
        lines.append(f"| {label(limit.object)} | {limit.rate:.0%} (of {limit.poses}; "
                     f"dense best y {limit.dense_best_y:.3f}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def object_table(results: list[RunResult], strategies: Iterable[str]) -> str:
    """Per object and strategy at the largest budget: force closure, best y, checked lifts."""
    budget = max(BUDGETS)
    attempts = check_attempts(budget)
    lines = ["| object | strategy | runs without force closure | best y | best-y trial lifts "
             "| checked answer lifts |", "|---|---|---|---|---|---|"]
    for obj in dict.fromkeys(r.object for r in results):
        for key in strategies:
            runs = [r for r in results if r.strategy == key and r.object == obj]
            if not runs:
                continue
            n = len(FRESH) * len(runs)
            lines.append(f"| {label(obj)} | {STRATEGIES[key][0]} | "
                         f"{sum(not r.closure for r in runs)}/{len(runs)} | "
                         f"{statistics.mean(r.best_y[str(budget)] for r in runs):.3f} | "
                         f"{exact(sum(r.answer(budget, 0).fresh_lifts for r in runs), n)} | "
                         f"{exact(sum(r.answer(budget, attempts).fresh_lifts for r in runs), n)}"
                         " |")
    return "\n".join(lines)


def load_runs(path: Path) -> list[RunResult]:
    """The runs of a JSON-lines runs file (a line cut short is skipped)."""
    if not path.is_file():
        return []
    runs = []
    for line in path.read_text().splitlines():
        try:
            data = json.loads(line)
        except json.JSONDecodeError:
            continue
        data["answers"] = [Answer(**a) for a in data["answers"]]
        runs.append(RunResult(**data))
    return runs


def report(results: list[RunResult], limits: list[Limit], header: str) -> str:
    """The page: header, the split's measurement, the comparison, per object, the limit."""
    strategies = [k for k in STRATEGIES if any(r.strategy == k for r in results)]
    shares, chosen = share_table(results)
    parts = [header,
             "## graspbo's answer by check size (the split's measurement)",
             split_table(results), shares,
             f"The share lifting most often: {chosen:.0%} (CHECK_SHARE is {CHECK_SHARE:.0%}).",
             f"## Equal executions (the check at its default share, {CHECK_SHARE:.0%}: "
             + ", ".join(f"{b}: {CANDIDATES} x {check_attempts(b)}" for b in BUDGETS) + ")",
             comparison_table(results, strategies),
             f"## Per object, {max(BUDGETS)} executions",
             object_table(results, strategies)]
    if limits:
        parts += ["## Robust limit", limit_table(results, limits)]
    return "\n\n".join(parts) + "\n"


def machine(workers: int, seconds: float, runs: int) -> str:
    """The machine and the wall time."""
    return (f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"load average {os.getloadavg()[0]:.1f} at the end; {runs} runs in "
            f"{seconds / 60:.1f} min with {workers} workers")


def main() -> None:
    """Run the missing runs, then print (and optionally write) the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ycb-dir", default=str(DEFAULT_YCB))
    parser.add_argument("--objects", default=",".join(OBJECTS))
    parser.add_argument("--unseen", action="store_true", help=f"add the objects of the rule: "
                                                                f"{UNSEEN_RULE}")
    parser.add_argument("--strategies", default=",".join(STRATEGIES))
    parser.add_argument("--runs", type=Path, default=DEFAULT_RUNS)
    parser.add_argument("--robust-limit", default="",
                        help="comma-separated objects whose robust limit is measured (first)")
    parser.add_argument("--dense", type=int, default=1024)
    parser.add_argument("--limit-poses", type=int, default=10)
    parser.add_argument("--limits", type=Path, default=None,
                        help="JSON file of measured robust limits (read, and written)")
    parser.add_argument("--tables-from", action="store_true",
                        help="print the tables of the runs file, run nothing")
    parser.add_argument("--output", type=Path, default=None)
    args = parser.parse_args()
    objects = [o for o in args.objects.split(",") if o] + (list(UNSEEN) if args.unseen else [])
    strategies = [s for s in args.strategies.split(",") if s]
    unknown = sorted(set(strategies) - set(STRATEGIES))
    if unknown:
        parser.error(f"unknown strategies {', '.join(unknown)}")
    missing = [k for k in strategies if STRATEGIES[k][1].startswith("peer:")
               and OPTIMIZERS[STRATEGIES[k][1].split(":")[1]].missing()]
    if missing:
        parser.error(f"strategies {', '.join(missing)} need the compare extra")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    done = {(r.object, r.strategy, r.seed): r for r in load_runs(args.runs)}
    jobs = [Job(obj, key, seed, args.ycb_dir) for seed in seeds for obj in objects
            for key in strategies if (obj, key, seed) not in done]
    limits_path = args.limits
    limits = ([Limit(**d) for d in json.loads(limits_path.read_text())]
              if limits_path is not None and limits_path.is_file() else [])
    start = time.perf_counter()
    if not args.tables_from:
        args.runs.parent.mkdir(parents=True, exist_ok=True)
        with ProcessPoolExecutor(args.workers) as pool:
            known = {limit.object for limit in limits}
            limit_futures = [pool.submit(robust_limit, obj, args.ycb_dir, args.dense,
                                         args.limit_poses)
                             for obj in args.robust_limit.split(",") if obj and obj not in known]

            def keep(measured: Future[Limit]) -> None:
                """Store a measured limit at once (a stopped bench keeps it)."""
                limits.append(measured.result())
                if limits_path is not None:
                    limits_path.write_text(json.dumps([asdict(lim) for lim in limits],
                                                      indent=1))

            for pending in limit_futures:
                pending.add_done_callback(keep)
            futures = [pool.submit(one_run, job) for job in jobs]
            for number, future in enumerate(as_completed(futures), 1):
                result = future.result()
                with args.runs.open("a") as file:
                    file.write(json.dumps(asdict(result)) + "\n")
                done[(result.object, result.strategy, result.seed)] = result
                print(f"[{number}/{len(jobs)}] {label(result.object)} {result.strategy} "
                      f"s{result.seed}: {result.seconds:.0f} s, {result.lifts_made} lifts",
                      flush=True)
            wait(limit_futures)
    results = [r for key, r in done.items()
               if key[0] in objects and key[1] in strategies and key[2] in seeds]
    limits = [limit for limit in limits if limit.object in objects]
    header = (f"Arm mode (CLASH on the iiwa), PyBullet, y_gr with the default weights, YCB "
              f"meshes, seeds {seeds.start}-{seeds.stop - 1}, objects "
              f"{', '.join(label(o) for o in objects)}; each answer lifted in "
              f"{len(FRESH)} fresh perturbed placements (default PerturbationSpec). "
              + ("Tables of the runs file." if args.tables_from
                 else machine(args.workers, time.perf_counter() - start, len(jobs)) + "."))
    text = report(results, limits, header)
    print(text)
    if args.output is not None:
        args.output.write_text(text)


if __name__ == "__main__":
    main()
