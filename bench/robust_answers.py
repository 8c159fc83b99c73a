"""Do the returned grasps lift? The answer of each search, lifted in fresh perturbed placements.

For every object and seed, a full ``graspbo optimize`` run (arm mode, y_gr with the search's
default Q_m weights, YCB meshes, 20 + 50 trials, lift test and robustness check:
``--candidates``, by default the optimizer's 5, x 5 perturbed lifts) with the gated search
(``graspbo``) and with unscented BO on top of it (``robust``). Then two grasps of each run are
lifted in 5 *fresh* perturbed placements (attempts 101-105, never seen by the check, so the
choice is not scored on the draws that made it): the best-y trial (what plain EI returns) and
the run's answer (the candidate that lifted most often in the check). Each fresh attempt is a
lift and a carry (the transport test, :mod:`graspbo.sim.transport`): a grasp's lifts are the
attempts whose lift held, its carries those whose object also stayed in the hand.

``--check lift,transport`` runs every search once per robustness check's test (the check lifts
its candidates, or lifts and carries them; :attr:`graspbo.optimize.OptimizeConfig.check_test`)
and compares their answers' lift and transport rates. ``--mode free`` runs the free hand
instead of the arm. ``--store FILE`` keeps every run, its check's attempts and the fresh
transports (child run ``<run>/fresh``, test ``"transport"``) in one run store, for
``graspbo fit-weights``. As ``graspbo optimize`` does by default, the check lifts (or lifts
and carries) its candidates in the other engine too and answers with the most successes in
both, and the answer is cross-checked there; ``--no-cross-check`` checks in the run's engine
only.

Run: ``python bench/robust_answers.py --seeds 4 --workers 2 --output docs/bench_robust.md``
(``--strategies graspbo`` runs the default search alone). ``--weights "default;0,1,0,0"`` runs
every search once per Q_m weighting (``;``-separated, as ``graspbo optimize --weights`` reads
them; ``default``: the search's own, :func:`graspbo.optimize.config.default_weights`) on the
same seeds and compares their lift rates.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from scipy import stats

from graspbo.choices import CHECK_TESTS, CheckTest, Mode, Strategy
from graspbo.experiments.intervals import Interval, proportion_difference
from graspbo.experiments.lift_data import FRESH_RUN
from graspbo.experiments.results import mean_ci
from graspbo.optimize import OptimizeConfig
from graspbo.optimize.robustness import attempt_figures
from graspbo.robots import DEFAULT_ROBOT
from graspbo.sim.objects.catalogue import catalogue_names
from graspbo.world import ENGINES, Engine, RobotSpec

if TYPE_CHECKING:
    from graspbo.optimize.lift_pool import RepeatedLift
    from graspbo.optimize.other_engine import OtherEngine
    from graspbo.store import RunStore, TrialRecord

OBJECTS = ("chips_can", "ycb_mug", "mustard_bottle", "lego_duplo", "power_drill")
OBJECT_FILES = (".urdf", ".obj", ".stl")
STRATEGIES: tuple[Strategy, ...] = ("graspbo", "robust")
FRESH = range(101, 106)
#: The ``--weights`` entry that leaves the search its own default weights.
DEFAULT_WEIGHTS = "default"
DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "ycb"


@dataclass(frozen=True)
class AnswerLifts:
    """Fresh perturbed lifts and carries of one run's best-y trial and of its answer."""

    object: str
    strategy: str
    seed: int
    best_lifts: int
    answer_lifts: int
    attempts: int
    closure: bool
    seconds: float
    extended: int = 0
    first_answer_lifts: int = 0
    weights: str = DEFAULT_WEIGHTS
    check: str = "lift"
    best_carries: int = 0
    answer_carries: int = 0
    #: Fresh carries of the answer the arm could not follow (counted as not carried).
    answer_unreachable: int = 0
    #: The answer's fresh transports in the other engine (0 attempts: none made): lifts held,
    #: objects carried.
    other_attempts: int = 0
    other_lifts: int = 0
    other_carries: int = 0


@dataclass(frozen=True)
class Job:
    """One run of the benchmark."""

    object: str
    strategy: Strategy
    seed: int
    ycb_dir: str
    candidates: int
    extension: int
    weights: str
    check: CheckTest
    mode: Mode
    store: str | None
    robot: str = DEFAULT_ROBOT
    engine: Engine = "pybullet"
    cross_check: bool = True

    @property
    def name(self) -> str:
        """The run's name in a shared store (unique per job of one invocation)."""
        label = Path(self.object).stem if self.object.endswith(OBJECT_FILES) else self.object
        weights = "w" + self.weights.replace(",", "_").replace(".", "p")
        robot = "" if self.robot == DEFAULT_ROBOT else f"{Path(self.robot).stem}-"
        engine = "" if self.engine == "pybullet" else f"-{self.engine}"
        return f"{robot}{label}-{self.strategy}-{weights}-{self.check}-s{self.seed}{engine}"


@dataclass(frozen=True)
class Fresh:
    """A grasp's fresh perturbed transports: how many lifted, were carried, were out of the
    arm's reach."""

    lifts: int
    carries: int
    unreachable: int


def one_run(job: Job) -> AnswerLifts:
    """Optimize, check, then lift and carry the best and the answer in fresh placements (and,
    when the check extended the run, the first check's answer too)."""
    from graspbo.executor import object_rest
    from graspbo.grasp import QualityWeights
    from graspbo.objective import records_force_closure
    from graspbo.optimize import GraspProblem, run_and_check
    from graspbo.optimize.other_engine import OtherEngine
    from graspbo.optimize.robustness import perturbed_world
    from graspbo.store import RunStore

    config = OptimizeConfig(object=job.object, mode=job.mode, seed=job.seed, robot=job.robot,
                            engine=job.engine,
                            strategy=job.strategy, ycb_dir=job.ycb_dir,
                            robustness_candidates=job.candidates,
                            robustness_extension=job.extension, check_test=job.check,
                            cross_check=job.cross_check,
                            weights=() if job.weights == DEFAULT_WEIGHTS
                            else QualityWeights.parse(job.weights).as_tuple())
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as directory, \
            RunStore(Path(job.store) if job.store else Path(directory) / "runs.db") as store, \
            GraspProblem(config) as problem:
        run = job.name
        checked = run_and_check(problem, store, run)
        result = checked.result
        assert checked.report is not None  # the bench always checks
        world, _ = perturbed_world(problem)
        by_index = {t.index: t for t in result.trials}
        answer = (result.best if checked.report.answer is None
                  else by_index[checked.report.answer.trial])
        fresh_run = f"{run}/{FRESH_RUN}"
        store.ensure_run(fresh_run, {"kind": FRESH_RUN, "run": run, "test": "transport",
                                     "attempts": list(FRESH)}, job.seed)
        tested: dict[int, Fresh] = {}

        def carries(trial: TrialRecord) -> Fresh:
            """The fresh transports of ``trial`` (each stored once)."""
            if trial.index not in tested:
                tested[trial.index] = fresh_transports(world, store, fresh_run, trial)
            return tested[trial.index]

        closure = any(records_force_closure(t.components) for t in result.trials)
        answer_tests = carries(answer)
        first = None if checked.first_report is None else checked.first_report.answer
        if checked.first_report is None or (first is not None and first.trial == answer.index):
            first_lifts = answer_tests.lifts  # not extended, or the same answer
        elif first is None:
            first_lifts = 0  # nothing closed within the first budget
        else:
            first_lifts = carries(by_index[first.trial]).lifts
        best_tests = carries(result.best)
        elsewhere = (other_transports(OtherEngine.of(config.world, object_rest(problem.executor)),
                                      store, fresh_run, answer)
                     if job.cross_check else None)
        store.finish_run(fresh_run)
        return AnswerLifts(job.object, job.strategy, job.seed, best_tests.lifts,
                           answer_tests.lifts, len(FRESH), closure,
                           time.perf_counter() - start, checked.extended, first_lifts,
                           job.weights, job.check, best_tests.carries, answer_tests.carries,
                           answer_tests.unreachable,
                           0 if elsewhere is None else len(FRESH),
                           0 if elsewhere is None else elsewhere.lifts,
                           0 if elsewhere is None else elsewhere.carries)


def fresh_transports(world: RepeatedLift, store: RunStore, fresh_run: str, trial: TrialRecord,
                     engine: str | None = None) -> Fresh:
    """The transports of ``trial`` at the fresh attempts :data:`FRESH` in ``world``, each
    stored in ``fresh_run`` (with ``engine`` when the world is the other engine's); none for a
    trial without a pose."""
    from graspbo.objective.frames import pose_from_dict
    from graspbo.store import TrialRecord

    if trial.pose is None:
        return Fresh(0, 0, 0)
    grasp = pose_from_dict(trial.pose)
    lifts = carried = unreachable = 0
    for attempt in FRESH:
        outcome = world.transport(grasp, attempt=attempt)
        lifts += outcome.lifted
        carried += outcome.success
        unreachable += outcome.reason == "transport_unreachable"
        where = {} if engine is None else {"engine": engine}
        store.append_trial(fresh_run, TrialRecord(
            index=len(store.trials(fresh_run)), phase="init", x=trial.x,
            y=1.0 if outcome.success else 0.0,
            components={"trial": trial.index, "attempt": attempt, **where,
                        "success": outcome.success, "lifted": outcome.lifted,
                        "reason": outcome.reason, **attempt_figures(outcome)},
            pose=trial.pose, failure=outcome.reason))
    return Fresh(lifts, carried, unreachable)


def other_transports(other: OtherEngine, store: RunStore, fresh_run: str,
                     answer: TrialRecord) -> Fresh | None:
    """The answer's fresh transports in the other engine's perturbed world
    (:func:`fresh_transports`); ``None`` when that world could not be built or the answer has
    no pose."""
    with other:
        if other.world is None or answer.pose is None:
            return None
        return fresh_transports(other.world, store, fresh_run, answer, other.engine)


def exact(successes: int, attempts: int) -> str:
    """``"12/25 (48%, 28%-69%)"``: a rate with its exact (Clopper-Pearson) 95 % interval
    (``"0/0"`` of no attempts)."""
    if attempts == 0:
        return "0/0"
    interval = stats.binomtest(successes, attempts).proportion_ci(0.95, method="exact")
    return (f"{successes}/{attempts} ({successes / attempts:.0%}, "
            f"{interval.low:.0%}-{interval.high:.0%})")


def transport_table(results: list[AnswerLifts]) -> str:
    """Per object and pooled, per check and weighting: the answer's and the best-y trial's
    fresh lift and transport rates with exact 95 % intervals, and the differences of each later
    check's answer rates from the first check's (Newcombe)."""
    lines = ["| object | strategy | Q_m weights | check | answer lifts | answer carried "
             "| not carried: out of the arm's reach | answer carried where the arm followed "
             "| best-y lifts | best-y carried |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    objects = list(dict.fromkeys(r.object for r in results))
    weightings = list(dict.fromkeys(r.weights for r in results))
    checks = list(dict.fromkeys(r.check for r in results))
    cells = [(s, w, c) for s in STRATEGIES for w in weightings for c in checks]
    for obj in (*objects, "all"):
        for strategy, weights, check in cells:
            runs = [r for r in results if (r.strategy, r.weights, r.check)
                    == (strategy, weights, check) and obj in ("all", r.object)]
            if not runs:
                continue
            n = sum(r.attempts for r in runs)
            carried = sum(r.answer_carries for r in runs)
            unreachable = sum(r.answer_unreachable for r in runs)
            label = Path(obj).stem if obj.endswith(OBJECT_FILES) else obj
            lines.append(f"| {label} | {strategy} | {weights} | {check} | "
                         f"{exact(sum(r.answer_lifts for r in runs), n)} | "
                         f"{exact(carried, n)} | {unreachable} | "
                         f"{exact(carried, n - unreachable)} | "
                         f"{exact(sum(r.best_lifts for r in runs), n)} | "
                         f"{exact(sum(r.best_carries for r in runs), n)} |")
    notes = []
    for strategy, weights in ((s, w) for s in STRATEGIES for w in weightings):
        base = [r for r in results if (r.strategy, r.weights, r.check)
                == (strategy, weights, checks[0])]
        for check in checks[1:]:
            other = [r for r in results if (r.strategy, r.weights, r.check)
                     == (strategy, weights, check)]
            if not base or not other:
                continue
            n_b, n_o = sum(r.attempts for r in base), sum(r.attempts for r in other)
            for what, field in (("lift", "answer_lifts"), ("transport", "answer_carries")):
                diff = proportion_difference(sum(getattr(r, field) for r in other), n_o,
                                             sum(getattr(r, field) for r in base), n_b)
                notes.append(f"- {strategy}, weights {weights}: answer {what} rate with check "
                             f"{check} minus {checks[0]}: {diff.text(2)} (95 % interval, "
                             "Newcombe; placements pooled)")
    return "\n".join(lines) + "\n\n" + "\n".join(notes)


def other_engine_table(results: list[AnswerLifts]) -> str:
    """Per object and pooled, per check: the answers' fresh lifts and carries in the other
    engine, with exact 95 % intervals (empty when no run made them)."""
    made = [r for r in results if r.other_attempts > 0]
    if not made:
        return ""
    lines = ["| object | check | answer lifts in the other engine "
             "| answer carried in the other engine |", "|---|---|---|---|"]
    checks = list(dict.fromkeys(r.check for r in made))
    for obj in (*dict.fromkeys(r.object for r in made), "all"):
        for check in checks:
            runs = [r for r in made if r.check == check and obj in ("all", r.object)]
            if not runs:
                continue
            n = sum(r.other_attempts for r in runs)
            label = Path(obj).stem if obj.endswith(OBJECT_FILES) else obj
            lines.append(f"| {label} | {check} | {exact(sum(r.other_lifts for r in runs), n)} "
                         f"| {exact(sum(r.other_carries for r in runs), n)} |")
    return "\n".join(lines)


def tables(results: list[AnswerLifts]) -> str:
    """Every table of ``results``: lifts, transports, and the other engine's when made."""
    text = f"{table(results)}\n\n{transport_table(results)}"
    other = other_engine_table(results)
    return f"{text}\n\n{other}" if other else text


def table(results: list[AnswerLifts]) -> str:
    """Per object and strategy: lift rates of the best-y trial and of the answer (of the
    runs of the first check's test)."""
    lines = ["| object | strategy | Q_m weights | runs with force closure | runs extended "
             "| best-y trial lifts | answer lifts without the extension | answer lifts |",
             "|---|---|---|---|---|---|---|---|"]
    checks = list(dict.fromkeys(r.check for r in results))
    results = [r for r in results if r.check == checks[0]]  # the other checks: transport_table
    objects = list(dict.fromkeys(r.object for r in results))  # in the order they were run
    weightings = list(dict.fromkeys(r.weights for r in results))
    for obj in (*objects, "all"):
        for strategy, weights in ((s, w) for s in STRATEGIES for w in weightings):
            runs = [r for r in results if r.strategy == strategy and r.weights == weights
                    and (obj == "all" or r.object == obj)]
            if not runs:
                continue
            n = sum(r.attempts for r in runs)
            best = sum(r.best_lifts for r in runs)
            answer = sum(r.answer_lifts for r in runs)
            first = sum(r.first_answer_lifts for r in runs)
            label = Path(obj).stem if obj.endswith(OBJECT_FILES) else obj
            lines.append(f"| {label} | {strategy} | {weights} | "
                         f"{sum(r.closure for r in runs)}/{len(runs)} | "
                         f"{sum(r.extended > 0 for r in runs)}/{len(runs)} | "
                         f"{best}/{n} ({best / n:.0%}) | {first}/{n} ({first / n:.0%}) | "
                         f"{answer}/{n} ({answer / n:.0%}) |")
    notes = weighting_notes(results, weightings)
    pooled = {s: [r for r in results if r.strategy == s and r.weights == weightings[0]]
              for s in STRATEGIES}
    for strategy, runs in pooled.items():
        if runs:
            n = sum(r.attempts for r in runs)
            diff = proportion_difference(sum(r.answer_lifts for r in runs), n,
                                         sum(r.best_lifts for r in runs), n)
            notes.append(f"- {strategy}: answer minus best-y lift rate {diff.text(2)} "
                         "(95 % interval, Newcombe; placements pooled)")
            gain = paired_gain(runs)
            if gain is not None:
                notes.append(f"- {strategy}: the extension's gain in the answer's lift rate "
                             f"{gain.text(3)} (paired by run, t interval over runs)")
    if all(pooled.values()):
        n_g = sum(r.attempts for r in pooled["graspbo"])
        n_r = sum(r.attempts for r in pooled["robust"])
        diff = proportion_difference(sum(r.answer_lifts for r in pooled["robust"]), n_r,
                                     sum(r.answer_lifts for r in pooled["graspbo"]), n_g)
        notes.append(f"- robust minus graspbo answer lift rate {diff.text(2)}")
    return "\n".join(lines) + "\n\n" + "\n".join(notes)


def weighting_notes(results: list[AnswerLifts], weightings: list[str]) -> list[str]:
    """Per strategy, each later weighting's best-y and answer lift rates minus the first's
    (the same seeds and objects; Newcombe intervals, placements pooled)."""
    notes = []
    for strategy in STRATEGIES:
        base = [r for r in results if r.strategy == strategy and r.weights == weightings[0]]
        for weights in weightings[1:]:
            other = [r for r in results if r.strategy == strategy and r.weights == weights]
            if not base or not other:
                continue
            n_b, n_o = sum(r.attempts for r in base), sum(r.attempts for r in other)
            for what, field in (("best-y trial", "best_lifts"), ("answer", "answer_lifts")):
                diff = proportion_difference(sum(getattr(r, field) for r in other), n_o,
                                             sum(getattr(r, field) for r in base), n_b)
                notes.append(f"- {strategy}: {what} lift rate with weights {weights} minus "
                             f"{weightings[0]}: {diff.text(2)} (95 % interval, Newcombe)")
    return notes


def paired_gain(runs: list[AnswerLifts]) -> Interval | None:
    """Mean per-run gain of the answer's lift rate over the first check's answer, with its
    95 % t interval (paired: the same run, the same fresh placements); ``None`` before two runs.
    """
    if len(runs) < 2:
        return None
    mean, half = mean_ci([(r.answer_lifts - r.first_answer_lifts) / r.attempts for r in runs])
    return Interval(mean, mean - half, mean + half)


def main() -> None:
    """Run every object x strategy x seed and print (and optionally write) the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ycb-dir", default=str(DEFAULT_YCB))
    parser.add_argument("--output", type=Path, default=None)
    parser.add_argument("--strategies", default=",".join(STRATEGIES),
                        help=f"comma-separated subset of {','.join(STRATEGIES)}")
    parser.add_argument("--objects", default=",".join(OBJECTS),
                        help="comma-separated catalogue names or object files (.urdf, .obj, "
                             f".stl); default {','.join(OBJECTS)}")
    parser.add_argument("--candidates", type=int,
                        default=OptimizeConfig.robustness_candidates,
                        help="candidates of the robustness check")
    parser.add_argument("--extend", type=int, default=OptimizeConfig.robustness_extension,
                        help="trials of the extension after a check whose answer drops")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds run from this one")
    parser.add_argument("--runs", type=Path, default=None, help="write every run's lifts "
                                                                "as JSON here")
    parser.add_argument("--weights", default=DEFAULT_WEIGHTS,
                        help="Q_m weightings, ';'-separated (default: the search's own)")
    parser.add_argument("--check", default="lift",
                        help="the robustness check's tests, comma-separated subset of "
                             f"{','.join(CHECK_TESTS)} (default lift)")
    parser.add_argument("--mode", choices=("arm", "free"), default="arm")
    parser.add_argument("--engine", choices=ENGINES, default="pybullet",
                        help="the physics engine the runs search and are checked in")
    parser.add_argument("--robot", default=DEFAULT_ROBOT,
                        help="a built-in robot (graspbo robots list) or a description file")
    parser.add_argument("--no-cross-check", action="store_true",
                        help="check in the run's engine only (default: as graspbo optimize, "
                             "the check's candidates tried in both engines)")
    parser.add_argument("--store", type=Path, default=None,
                        help="keep every run in this run store (default: none kept)")
    parser.add_argument("--tables-from", type=Path, default=None,
                        help="print the tables of the runs a --runs file holds (a stopped "
                             "bench's), run nothing")
    args = parser.parse_args()
    if args.tables_from is not None:
        stored = [AnswerLifts(**r) for r in json.loads(args.tables_from.read_text())]
        print(tables(stored))
        return
    named = [s for s in args.strategies.split(",") if s]
    unknown = sorted(set(named) - set(STRATEGIES))
    if unknown:
        parser.error(f"unknown strategies {', '.join(unknown)}")
    known: dict[str, Strategy] = {s: s for s in STRATEGIES}
    strategies = [known[s] for s in named]
    objects = [o for o in args.objects.split(",") if o]
    unknown = [o for o in objects if o not in catalogue_names()
               and not (o.endswith(OBJECT_FILES) and Path(o).is_file())]
    if unknown:
        parser.error(f"unknown objects {', '.join(unknown)}")
    weightings = [w.strip() for w in args.weights.split(";") if w.strip()]
    from graspbo.grasp import QualityWeights
    for weights in (w for w in weightings if w != DEFAULT_WEIGHTS):
        try:
            QualityWeights.parse(weights)
        except ValueError as error:
            parser.error(str(error))
    tests: dict[str, CheckTest] = {t: t for t in CHECK_TESTS}
    named = [t for t in args.check.split(",") if t]
    if not named or set(named) - set(tests):
        parser.error(f"--check takes a comma-separated subset of {','.join(CHECK_TESTS)}")
    checks = [tests[t] for t in named]
    mode: Mode = "free" if args.mode == "free" else "arm"
    store = None if args.store is None else str(args.store)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    try:
        RobotSpec(name=args.robot, mount=mode)
    except ValueError as error:
        parser.error(str(error))
    jobs = [Job(obj, strategy, seed, args.ycb_dir, args.candidates, args.extend, weights,
                check, mode, store, args.robot, args.engine, not args.no_cross_check)
            for seed in seeds for obj in objects for strategy in strategies
            for weights in weightings for check in checks]
    start = time.perf_counter()
    results = []
    with ProcessPoolExecutor(args.workers) as pool:
        for result in pool.map(one_run, jobs):  # seed by seed: a stopped bench keeps seeds
            results.append(result)
            if args.runs is not None:
                args.runs.write_text(json.dumps([asdict(r) for r in results], indent=1))
    machine = (f"{platform.machine()}, {os.cpu_count()} cores, Python "
               f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the "
               f"end; {len(jobs)} runs in {(time.perf_counter() - start) / 60:.1f} min with "
               f"{args.workers} workers")
    where_checked = ("in the run's engine only" if args.no_cross_check
                     else "in both engines")
    text = (f"Robot {args.robot}, {mode} mode, {args.engine}, y_gr (Q_m weights "
            f"{' and '.join(weightings)}), YCB "
            f"meshes, 20 + 50 trials (extension "
            f"{args.extend}), seeds {seeds.start}-{seeds.stop - 1}, "
            f"check {' and '.join(checks)} ({where_checked}), "
            f"5 fresh perturbed placements per grasp (default PerturbationSpec), each lifted "
            f"and carried. {machine}."
            f"\n\n{tables(results)}\n")
    print(text)
    if args.output is not None:
        args.output.write_text(text)


if __name__ == "__main__":
    main()
