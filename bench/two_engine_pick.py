"""Which answer transfers: the check's pick by its own engine's lifts, or by both engines'.

For each object and seed a default run searches in ``--engine`` (``graspbo optimize OBJ --mode M
--engine E --seed S --no-cross-check``: its robustness check lifts the five best distinct
force-closure grasps five times each in its own engine's perturbed world). The same candidates
are then lifted five times in the other engine's perturbed world (attempts 1-5, the check's),
and two answers are picked from the candidates:

- ``own``: the most lifts in the run's engine, then the higher y (``--no-cross-check``'s rule);
- ``both``: the most lifts in both engines together, then in the run's, then the higher y
  (:func:`graspbo.optimize.robustness.choose_answer`, the default of ``graspbo optimize``).

Each answer is lifted 10 times in fresh perturbed placements (attempts 6-15, which neither
check saw) in each engine. ``--check transport`` makes every attempt, the run's check's
included, a lift and a carry (``graspbo optimize --check transport``) and counts carries. The
table gives, per object and pooled, the runs whose pick changed, each rule's fresh rate in each
engine with its exact 95 % interval, and the paired difference ``both - own`` (per run, t
interval). Runs without a force-closure grasp have no check and no pick, and are counted apart.

Finished runs are appended to a JSON-lines file (``--runs``), so a stopped bench resumes with
the runs it lacks; ``--tables-from FILE`` prints the tables of a runs file and runs nothing.

Run: ``OMP_NUM_THREADS=1 python bench/two_engine_pick.py --ycb-dir DIR --mode free|arm
[--engine pybullet|mujoco] [--check lift|transport] [--seeds 10] [--workers 2] [--runs FILE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from graspbo.choices import CHECK_TESTS, CheckTest
from graspbo.experiments.results import mean_ci
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.lift_pool import attempt_test
from graspbo.optimize.other_engine import ENGINE_NAMES, other_world
from graspbo.optimize.robustness import (
    CandidateRobustness,
    choose_answer,
    colliding_links,
    lift_rate_interval,
)
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.store import ReadOnlyRunStore
from graspbo.world import Engine, ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec, build_world

OBJECTS = ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo")
#: The check's attempts (both engines), and the fresh ones every answer is lifted at.
CHECK_ATTEMPTS = range(1, 6)
FRESH_ATTEMPTS = range(6, 16)
RULES = ("own", "both")


def _world(obj: str, engine: Engine, mode: str, seed: int, ycb_dir: str | None
           ) -> PerturbedExecutor:
    spec = WorldSpec(ObjectSpec(obj, ycb_dir=ycb_dir), robot=RobotSpec(mount=mode),  # type: ignore[arg-type]
                     engine=engine, perturbation=PerturbationSpec(), seed=seed)
    world = build_world(spec)
    assert isinstance(world, PerturbedExecutor)
    return world


def one_run(obj: str, seed: int, mode: str, engine: Engine, ycb_dir: str | None,
            check: CheckTest = "lift") -> dict[str, Any]:
    """The run of ``obj`` and ``seed``, both picks and their fresh lifts (or carries, for
    ``check`` transport) in both engines."""
    other = other_world(WorldSpec(ObjectSpec(obj), robot=RobotSpec(mount=mode),  # type: ignore[arg-type]
                                  engine=engine))[0].engine
    with tempfile.TemporaryDirectory() as folder:
        store = Path(folder) / "runs.db"
        command = [sys.executable, "-m", "graspbo", "optimize", obj, "--mode", mode, "--engine",
                   engine, "--seed", str(seed), "--store", str(store), "--no-cross-check",
                   "--check", check, "-q", "--name", "r"]
        if ycb_dir:
            command += ["--ycb-dir", ycb_dir]
        subprocess.run(command, capture_output=True, text=True, check=True)
        with ReadOnlyRunStore(store) as runs:
            trials = {t.index: t for t in runs.trials("r")}
            checks = runs.trials("r/robustness") if len(runs.list_runs()) > 1 else []
    own: dict[int, int] = {}
    for attempt in checks:
        index = int(attempt.components["trial"])
        own[index] = own.get(index, 0) + int(attempt.y > 0.0)
    record: dict[str, Any] = {"object": obj, "seed": seed, "mode": mode, "engine": engine,
                              "other": other, "check": check, "candidates": []}
    if not own:
        return record
    elsewhere = _world(obj, other, mode, seed, ycb_dir)
    here = _world(obj, engine, mode, seed, ycb_dir)
    poses = {index: pose_from_dict(trials[index].pose or {}) for index in own}
    try:
        results = [CandidateRobustness(
            index, trials[index].y, lifts, len(CHECK_ATTEMPTS),
            sum(attempt_test(elsewhere, poses[index], a, check).success for a in CHECK_ATTEMPTS),
            len(CHECK_ATTEMPTS), colliding_links=colliding_links(trials[index].components))
            for index, lifts in own.items()]
        picks = {"own": max(results, key=lambda c: (c.clear, c.lifts, c.y)).trial,
                 "both": choose_answer(results).trial}  # type: ignore[union-attr]
        fresh = {}
        for rule, index in picks.items():
            fresh[rule] = {world_engine: sum(attempt_test(world, poses[index], a, check).success
                                             for a in FRESH_ATTEMPTS)
                           for world_engine, world in ((engine, here), (other, elsewhere))}
    finally:
        elsewhere.close()
        here.close()
    record["candidates"] = [[c.trial, c.y, c.lifts, c.other_lifts] for c in results]
    record |= {"picks": picks, "fresh": fresh}
    return record


def _rate(lifts: int, attempts: int) -> str:
    low, high = lift_rate_interval(lifts, attempts)
    share = 100 * lifts / attempts
    return f"{lifts}/{attempts} ({share:.0f} %, {100 * low:.0f}-{100 * high:.0f} %)"


def tables(records: list[dict[str, Any]]) -> str:
    """The markdown table of the runs in ``records`` (one mode and search engine)."""
    engine, other = records[0]["engine"], records[0]["other"]
    n = len(FRESH_ATTEMPTS)
    head = ("| object | runs | no check | pick changed | "
            + " | ".join(f"{rule} pick, in {ENGINE_NAMES[where]}"
                         for where in (other, engine) for rule in RULES)
            + f" | both - own in {ENGINE_NAMES[other]} | both - own in {ENGINE_NAMES[engine]} |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for name in (*OBJECTS, "all"):
        rows = [r for r in records if name in ("all", r["object"])]
        if not rows:
            continue
        picked = [r for r in rows if "picks" in r]
        changed = sum(r["picks"]["own"] != r["picks"]["both"] for r in picked)
        cells = []
        for where in (other, engine):
            for rule in RULES:
                cells.append(_rate(sum(r["fresh"][rule][where] for r in picked), n * len(picked))
                             if picked else "–")
        for where in (other, engine):
            gaps = [(r["fresh"]["both"][where] - r["fresh"]["own"][where]) / n for r in picked]
            mean, half = mean_ci(gaps)
            cells.append("–" if not picked else
                         f"{100 * mean:+.1f} [{100 * (mean - half):+.1f}, "
                         f"{100 * (mean + half):+.1f}]" if np.isfinite(half)
                         else f"{100 * mean:+.1f}")
        label = f"**{name}**" if name == "all" else name
        lines.append(f"| {label} | {len(rows)} | {len(rows) - len(picked)} | {changed} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--mode", choices=("free", "arm"), default="free")
    parser.add_argument("--engine", choices=("pybullet", "mujoco"), default="pybullet")
    parser.add_argument("--check", choices=CHECK_TESTS, default="lift",
                        help="what every attempt makes: a lift, or a lift and a carry")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    parser.add_argument("--runs", type=Path, help="JSON-lines file of finished runs (resumed)")
    parser.add_argument("--tables-from", type=Path, help="print the tables of a runs file")
    args = parser.parse_args(argv)
    if args.tables_from is not None:
        print(tables([json.loads(line) for line in args.tables_from.read_text().splitlines()]))
        return
    if args.workers < 1 or args.seeds < 1:
        parser.error("--workers and --seeds must be at least 1")
    runs_file = args.runs or Path(tempfile.mkdtemp()) / "runs.jsonl"
    done = ([json.loads(line) for line in runs_file.read_text().splitlines()]
            if runs_file.exists() else [])
    have = {(r["object"], r["seed"], r["mode"], r["engine"], r.get("check", "lift"))
            for r in done}
    jobs = [(obj, seed) for seed in range(args.first_seed, args.first_seed + args.seeds)
            for obj in OBJECTS
            if (obj, seed, args.mode, args.engine, args.check) not in have]
    start = time.perf_counter()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {args.mode} mode, runs in "
          f"{ENGINE_NAMES[args.engine]}, seeds {args.first_seed}-"
          f"{args.first_seed + args.seeds - 1}, check {args.check}; {len(jobs)} runs to make, "
          f"{len(done)} stored",
          file=sys.stderr, flush=True)
    with ProcessPoolExecutor(args.workers) as pool:
        futures = [pool.submit(one_run, obj, seed, args.mode, args.engine, args.ycb_dir,
                               args.check) for obj, seed in jobs]
        with runs_file.open("a") as out:
            for count, future in enumerate(futures, 1):
                record = future.result()
                out.write(json.dumps(record) + "\n")
                out.flush()
                done.append(record)
                print(f"{count}/{len(jobs)} {record['object']} seed {record['seed']} "
                      f"({time.perf_counter() - start:.0f} s)", file=sys.stderr, flush=True)
    mine = [r for r in done if r["mode"] == args.mode and r["engine"] == args.engine
            and r.get("check", "lift") == args.check
            and args.first_seed <= r["seed"] < args.first_seed + args.seeds]
    print(tables(mine))
    print(f"\n{len(mine)} runs, {time.perf_counter() - start:.0f} s; runs file {runs_file}")


if __name__ == "__main__":
    main()
