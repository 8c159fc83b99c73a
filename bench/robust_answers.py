"""Do the returned grasps lift? The answer of each search, lifted in fresh perturbed placements.

For every object and seed, a full ``graspbo optimize`` run (arm mode, y_gr with the search's
default Q_m weights, YCB meshes, 20 + 50 trials, lift test and robustness check:
``--candidates``, by default the optimizer's 5, x 5 perturbed lifts) with the gated search
(``graspbo``) and with unscented BO on top of it (``robust``). Then two grasps of each run are
lifted in 5 *fresh* perturbed placements (attempts 101-105, never seen by the check, so the
choice is not scored on the draws that made it): the best-y trial (what plain EI returns) and
the run's answer (the candidate that lifted most often in the check).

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
from typing import Any

from graspbo.choices import Strategy
from graspbo.experiments.intervals import Interval, proportion_difference
from graspbo.experiments.results import mean_ci
from graspbo.optimize import OptimizeConfig
from graspbo.sim.objects.catalogue import catalogue_names

OBJECTS = ("chips_can", "ycb_mug", "mustard_bottle", "lego_duplo", "power_drill")
OBJECT_FILES = (".urdf", ".obj", ".stl")
STRATEGIES: tuple[Strategy, ...] = ("graspbo", "robust")
FRESH = range(101, 106)
#: The ``--weights`` entry that leaves the search its own default weights.
DEFAULT_WEIGHTS = "default"
DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "ycb"


@dataclass(frozen=True)
class AnswerLifts:
    """Fresh perturbed lifts of one run's best-y trial and of its answer."""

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


def one_run(job: tuple[str, Strategy, int, str, int, int, str]) -> AnswerLifts:
    """Optimize, check, then lift the best and the answer in fresh placements (and, when the
    check extended the run, the first check's answer too)."""
    obj, strategy, seed, ycb_dir, candidates, extension, weights = job
    from graspbo.grasp import QualityWeights
    from graspbo.objective import records_force_closure
    from graspbo.objective.frames import pose_from_dict
    from graspbo.optimize import GraspProblem, run_and_check, summarize
    from graspbo.optimize.robustness import perturbed_world
    from graspbo.store import RunStore

    config = OptimizeConfig(object=obj, mode="arm", seed=seed, strategy=strategy,
                            ycb_dir=ycb_dir, robustness_candidates=candidates,
                            robustness_extension=extension,
                            weights=() if weights == DEFAULT_WEIGHTS
                            else QualityWeights.parse(weights).as_tuple())
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as directory, \
            RunStore(Path(directory) / "runs.db") as store, GraspProblem(config) as problem:
        checked = run_and_check(problem, store, "bench")
        result = checked.result
        summary = summarize(problem, checked, Path(directory) / "files",
                            store_path=Path(directory) / "runs.db")
        world, _ = perturbed_world(problem)
        by_index = {t.index: t for t in result.trials}
        answer = by_index[summary["answer_trial"]]

        def lifts(pose: dict[str, Any] | None) -> int:
            if pose is None:
                return 0
            grasp = pose_from_dict(pose)
            return sum(world.lift(grasp, attempt=a).success for a in FRESH)

        closure = any(records_force_closure(t.components) for t in result.trials)
        answer_lifts = lifts(answer.pose)
        first = None if checked.first_report is None else checked.first_report.answer
        if checked.first_report is None or (first is not None and first.trial == answer.index):
            first_lifts = answer_lifts  # not extended, or the same answer
        elif first is None:
            first_lifts = 0  # nothing closed within the first budget
        else:
            first_lifts = lifts(by_index[first.trial].pose)
        return AnswerLifts(obj, strategy, seed, lifts(result.best.pose), answer_lifts,
                           len(FRESH), closure, time.perf_counter() - start, checked.extended,
                           first_lifts, weights)


def table(results: list[AnswerLifts]) -> str:
    """Per object and strategy: lift rates of the best-y trial and of the answer."""
    lines = ["| object | strategy | Q_m weights | runs with force closure | runs extended "
             "| best-y trial lifts | answer lifts without the extension | answer lifts |",
             "|---|---|---|---|---|---|---|---|"]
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
    args = parser.parse_args()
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
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(obj, strategy, seed, args.ycb_dir, args.candidates, args.extend, weights)
            for obj in objects for strategy in strategies for weights in weightings
            for seed in seeds]
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one_run, jobs))
    machine = (f"{platform.machine()}, {os.cpu_count()} cores, Python "
               f"{platform.python_version()}, load average {os.getloadavg()[0]:.1f} at the "
               f"end; {len(jobs)} runs in {(time.perf_counter() - start) / 60:.1f} min with "
               f"{args.workers} workers")
    text = (f"Arm mode, y_gr (Q_m weights {' and '.join(weightings)}), YCB meshes, 20 + 50 "
            f"trials (extension "
            f"{args.extend}), seeds {seeds.start}-{seeds.stop - 1}, "
            f"5 fresh perturbed placements per grasp (default PerturbationSpec). {machine}."
            f"\n\n{table(results)}\n")
    print(text)
    if args.output is not None:
        args.output.write_text(text)
    if args.runs is not None:
        args.runs.write_text(json.dumps([asdict(r) for r in results], indent=1))


if __name__ == "__main__":
    main()
