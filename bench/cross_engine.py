"""Transfer between the engines: answers found in one engine lifted in the other's perturbed world.

Default free-hand runs (``graspbo optimize OBJ --mode free --engine E --seed S``; ``--mode
arm``: the hand on the arm, rows marked "(arm)") of the five benchmark objects in PyBullet and
in MuJoCo: their robustness check lifts its candidates in both engines and answers with the one
of most lifts in both (the default); ``--no-cross-check`` makes the runs check in their own
engine only. Each answer is lifted ``--lifts`` times in the other engine's perturbed world
(default :class:`graspbo.world.PerturbationSpec`, the run's seed) at fresh placements
(attempts past the five the robustness check used, in either engine), the object starting where
it rests in the engine the answer was found in, as the runs' own cross-check starts it. Prints
one row per run and the pooled lift rates with their exact 95 % intervals. ``--robot`` (a
built-in robot or a robot description file; default the paper's CLASH) is the robot of every
run and lift; a robot one of the engines does not build is refused before any run.

Run: ``.venv/bin/python bench/cross_engine.py [--seeds 2] [--first-seed 0] [--mode free|arm]
[--lifts 10] [--objects NAME|FILE ...] [--ycb-dir DIR] [--robot NAME|FILE.toml]
[--no-cross-check]``.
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
from pathlib import Path

from graspbo.choices import Mode
from graspbo.executor import object_rest
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.other_engine import other_world
from graspbo.optimize.robustness import lift_rate_interval
from graspbo.robots import DEFAULT_ROBOT
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.world import Engine, ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec, build_world
from graspbo.world.spec import ENGINE_NAMES

OBJECTS = ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo")
OTHER: dict[Engine, Engine] = {"pybullet": "mujoco", "mujoco": "pybullet"}
#: Attempts the runs' robustness checks used (1 to 5): the transfer lifts start past them.
CHECK_ATTEMPTS = 5


def optimize(obj: str, engine: Engine, seed: int, store: Path,
             ycb_dir: str | None, mode: Mode = "free",
             robot: str = DEFAULT_ROBOT, cross_check: bool = True) -> dict[str, object]:
    """One default run (free hand, or hand on the arm) of ``robot``, its check in both engines
    unless not ``cross_check``; its summary."""
    command = [sys.executable, "-m", "graspbo", "optimize", obj, "--mode", mode, "--engine",
               engine, "--seed", str(seed), "--store", str(store), "-q", "--robot", robot]
    if not cross_check:
        command.append("--no-cross-check")
    if ycb_dir:
        command += ["--ycb-dir", ycb_dir]
    output = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    line = next(row for row in output.splitlines() if row.startswith("summary: "))
    return json.loads(Path(line.removeprefix("summary: ").strip()).read_text())


def transfer(obj: str, engine: Engine, seed: int, pose: dict[str, object], lifts: int,
             ycb_dir: str | None, mode: Mode = "free", robot: str = DEFAULT_ROBOT) -> int:
    """How many of ``lifts`` fresh perturbed placements hold the pose in ``engine``, the
    object starting where it rests in the engine the pose was found in (as the runs'
    cross-check starts it: :func:`graspbo.optimize.other_engine.other_world`)."""
    found_in = WorldSpec(ObjectSpec(obj, ycb_dir=ycb_dir),
                         robot=RobotSpec(name=robot, mount=mode), engine=OTHER[engine])
    run_world = build_world(found_in)
    rest = object_rest(run_world)
    run_world.close()
    spec, _ = other_world(found_in.perturbed(PerturbationSpec()).reseeded(seed), rest)
    world = build_world(spec)
    assert isinstance(world, PerturbedExecutor)
    first = 1 + CHECK_ATTEMPTS
    with world:
        return sum(world.lift(pose_from_dict(pose), attempt=a).success
                   for a in range(first, first + lifts))


def rate(lifts: int, attempts: int) -> str:
    """``"41/50 = 82 % (69-91 %)"``."""
    low, high = lift_rate_interval(lifts, attempts)
    return (f"{lifts}/{attempts} = {100 * lifts / attempts:.0f} % "
            f"({100 * low:.0f}-{100 * high:.0f} %)")


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line; a robot either engine cannot build in the mode, refused in one line."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--mode", choices=("free", "arm"), default="free")
    parser.add_argument("--lifts", type=int, default=10)
    parser.add_argument("--objects", nargs="+", default=list(OBJECTS),
                        help="the objects to run: catalogue names or URDF/mesh paths "
                             "(default the five benchmark objects)")
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    parser.add_argument("--no-cross-check", action="store_true",
                        help="runs that check in their own engine only (the answer by its "
                             "lifts there)")
    parser.add_argument("--robot", default=DEFAULT_ROBOT,
                        help="a built-in robot (graspbo robots list) or a robot description "
                             f"file (default {DEFAULT_ROBOT}); both engines must build it")
    args = parser.parse_args(argv)
    mode: Mode = "arm" if args.mode == "arm" else "free"
    try:
        robot = RobotSpec(name=args.robot, mount=mode)
    except ValueError as error:
        parser.error(str(error))
    for engine in OTHER:  # every answer is found in one engine and lifted in the other
        try:
            WorldSpec(ObjectSpec(OBJECTS[0]), robot=robot, engine=engine)
        except ValueError as error:
            parser.error(f"every answer is lifted in both engines, and {error}")
    return args


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    start = time.perf_counter()
    robot = "" if args.robot == DEFAULT_ROBOT else f"robot {args.robot}, "
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {robot}{args.mode} mode, {args.seeds} seeds "
          f"from {args.first_seed}, {args.lifts} lifts each; the runs' checks "
          + ("in their own engine only" if args.no_cross_check else "in both engines"))
    mark = " (arm)" if args.mode == "arm" else ""
    print("| object | seed | found in | check (own engine) | check (other engine) | lifted in "
          "| lifts |")
    print("|---|---|---|---|---|---|---|")
    pooled: dict[Engine, list[int]] = {"pybullet": [0, 0], "mujoco": [0, 0]}
    with tempfile.TemporaryDirectory() as directory:
        store = Path(directory) / "runs.db"
        for obj in args.objects:
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                for engine in ("pybullet", "mujoco"):
                    summary = optimize(obj, engine, seed, store, args.ycb_dir, args.mode,
                                       args.robot, not args.no_cross_check)
                    answer = summary["answer"]
                    assert isinstance(answer, dict)
                    pose = summary["answer_pose"]
                    assert isinstance(pose, dict)
                    other = OTHER[engine]
                    held = transfer(obj, other, seed, pose, args.lifts, args.ycb_dir, args.mode,
                                    args.robot)
                    pooled[engine][0] += held
                    pooled[engine][1] += args.lifts
                    own = (f"{answer['lifts']}/{answer['attempts']}"
                           if answer.get("attempts") else "none")
                    there = (f"{answer['other_lifts']}/{answer['other_attempts']}"
                             if answer.get("other_attempts") else "–")
                    print(f"| {Path(obj).name} | {seed} | {ENGINE_NAMES[engine]}{mark} | {own} "
                          f"| {there} | {ENGINE_NAMES[other]} | {held}/{args.lifts} |",
                          flush=True)
    print()
    for engine, (held, attempts) in pooled.items():
        print(f"found in {ENGINE_NAMES[engine]}, lifted in {ENGINE_NAMES[OTHER[engine]]}: "
              f"{rate(held, attempts)} at 95 %")
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
