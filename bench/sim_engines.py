"""PyBullet and MuJoCo side by side on the same poses, the hand free and on the arm: one
evaluation (for the arm: the gate's IK and approach, close and record) and one lift test per
pose, median wall times per object (of the feasible evaluations, and of every lift test) and
their ratio, one run.

Run: ``.venv/bin/python bench/sim_engines.py [--ycb-dir DIR]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time

from graspbo.executor import Executor
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

OBJECTS = ("chips_can", "mustard_bottle", "ycb_mug")
MOUNTS = ("free", "arm")
#: Top poses: (roll, x offset, y offset).
POSES = ((0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (1.2, 0.005, 0.0), (0.0, 0.0, 0.01), (2.0, -0.01, 0.0))


def _median_times(world: Executor, lift: bool) -> tuple[float, int]:
    """Median wall time of the feasible evaluations (or of every lift test) over
    :data:`POSES`, and how many were feasible (or held); ``nan`` without a feasible one."""
    times, counted = [], 0
    for roll, dx, dy in POSES:
        pose = top_grasp_pose(world, roll=roll, offset=(dx, dy))  # type: ignore[arg-type]
        start = time.perf_counter()
        if lift:
            counted += world.lift(pose).success
        elif world.execute(pose).feasible:
            counted += 1
        else:
            continue
        times.append(time.perf_counter() - start)
    return (statistics.median(times) if times else math.nan), counted


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; {len(POSES)} top poses per object")
    print("| object | hand | engine | evaluation (ms) | lift test (ms) | feasible | "
          "lifts held |")
    print("|---|---|---|---|---|---|---|")
    for mount in MOUNTS:
        for name in OBJECTS:
            medians = {}
            for engine in ("pybullet", "mujoco"):
                world = build_world(WorldSpec(ObjectSpec(name, ycb_dir=args.ycb_dir),
                                              RobotSpec(mount=mount),  # type: ignore[arg-type]
                                              engine=engine))  # type: ignore[arg-type]
                try:
                    evaluation, feasible = _median_times(world, lift=False)
                    lift, held = _median_times(world, lift=True)
                finally:
                    world.close()
                medians[engine] = (evaluation, lift)
                print(f"| {name} | {mount} | {engine} | {1e3 * evaluation:.1f} | "
                      f"{1e3 * lift:.1f} | {feasible}/{len(POSES)} | {held}/{len(POSES)} |")
            bullet, mujoco = medians["pybullet"], medians["mujoco"]
            print(f"| {name} | {mount} | ratio PyBullet/MuJoCo | {bullet[0] / mujoco[0]:.2f}x | "
                  f"{bullet[1] / mujoco[1]:.2f}x | | |")


if __name__ == "__main__":
    main()
