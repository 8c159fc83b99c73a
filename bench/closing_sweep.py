"""Is the gate's closing sweep sound, and what does it cost? Random poses of each world's pose
space that its feasibility check accepts are swept (``closing_reaches``) and then executed: a
pose the sweep rejects must touch nothing (no fingertip contact, no hand link in the object);
a pose it accepts may still close on air (the sweep is conservative).

Run: ``.venv/bin/python bench/closing_sweep.py [--poses N] [--ycb-dir DIR]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

from graspbo.executor import ClosingQueries
from graspbo.optimize import GraspProblem, OptimizeConfig

#: (object, mode, engine, robot) of each row.
WORLDS = (
    ("mustard_bottle", "free", "pybullet", "clash"),
    ("ycb_mug", "free", "pybullet", "clash"),
    ("lego_duplo", "arm", "pybullet", "clash"),
    ("chips_can", "arm", "pybullet", "clash"),
    ("lego_duplo", "free", "mujoco", "clash"),
    ("mustard_bottle", "arm", "mujoco", "clash"),
    ("power_drill", "arm", "mujoco", "clash"),
    ("mustard_bottle", "free", "pybullet", "panda"),
    ("mustard_bottle", "arm", "pybullet", "panda"),
    ("ycb_mug", "arm", "mujoco", "panda"),
    ("ycb_mug", "free", "pybullet", "pr2-gripper"),
    ("chips_can", "free", "mujoco", "pr2-gripper"),
)


def _row(world: tuple[str, str, str, str], poses: int, ycb_dir: str | None) -> str:
    name, mode, engine, robot = world
    config = OptimizeConfig(object=name, mode=mode, engine=engine, robot=robot,  # type: ignore[arg-type]
                            ycb_dir=ycb_dir)
    rng = np.random.default_rng(0)
    with GraspProblem(config) as problem:
        executor = problem.executor
        assert isinstance(executor, ClosingQueries)
        space = problem.pose_space.space
        candidates = problem.decode_many(space.from_unit(rng.random((poses, space.dim))))
        checked = [pose for pose, reason in zip(candidates, executor.check_many(candidates),
                                                 strict=True) if reason is None]
        times, reaches = [], []
        for pose in checked:
            start = time.perf_counter()
            reaches.append(bool(executor.closing_reaches([pose])[0]))
            times.append(time.perf_counter() - start)
        touched = [bool(outcome.true_contacts or outcome.colliding_links)
                   for outcome in (executor.execute(pose) for pose in checked)]
    rejected = [t for t, r in zip(touched, reaches, strict=True) if not r]
    accepted = [t for t, r in zip(touched, reaches, strict=True) if r]
    median = 1e3 * statistics.median(times) if times else float("nan")
    return (f"| {name} | {mode} | {engine} | {robot} | {len(checked)}/{poses} | "
            f"{len(rejected)} | **{sum(rejected)}** | {len(accepted)} | "
            f"{len(accepted) - sum(accepted)} | {median:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=60, help="random poses per world")
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}; "
          f"{args.poses} uniform random poses of each pose space, seed 0")
    print()
    print("| object | mode | engine | robot | feasible | sweep rejects | of those touched | "
          "sweep accepts | of those on air | ms a sweep (median) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for world in WORLDS:
        print(_row(world, args.poses, args.ycb_dir), flush=True)


if __name__ == "__main__":
    main()
