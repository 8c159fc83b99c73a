"""PyBullet and MuJoCo side by side on the same poses, the hand free and on the arm: one
evaluation (for the arm: the gate's IK and approach, close and record) and one lift test per
pose, median wall times per object (of the feasible evaluations, and of every lift test) and
their ratio, one run; then where a feasible evaluation's time goes in each engine: how many
physics steps it takes, their time, and the rest (the closing law, the checks, the gate, the
contact record), and for MuJoCo the step's collision and constraint phases (its own timers).

Run: ``.venv/bin/python bench/sim_engines.py [--ycb-dir DIR]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco

from graspbo.executor import Executor
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

OBJECTS = ("chips_can", "mustard_bottle", "ycb_mug")
MOUNTS = ("free", "arm")
ENGINES = ("pybullet", "mujoco")
#: Top poses: (roll, x offset, y offset).
POSES = ((0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (1.2, 0.005, 0.0), (0.0, 0.0, 0.01), (2.0, -0.01, 0.0))
#: MuJoCo's timers of a step's phases reported (microseconds a step).
MUJOCO_PHASES = {"collision": mujoco.mjtTimer.mjTIMER_POS_COLLISION,
                 "constraint": mujoco.mjtTimer.mjTIMER_CONSTRAINT}


@dataclass
class StepMeter:
    """Counts and times the physics steps of a scene whose ``step`` it wraps."""

    steps: int = 0
    seconds: float = 0.0

    def wrap(self, step: Callable[[], None]) -> Callable[[], None]:
        """``step``, counted and timed."""
        def timed() -> None:
            start = time.perf_counter()
            step()
            self.seconds += time.perf_counter() - start
            self.steps += 1
        return timed


@dataclass
class Profile:
    """Per feasible evaluation: wall time, steps, time in steps, MuJoCo's phase times."""

    wall: list[float] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    physics: list[float] = field(default_factory=list)
    phases: dict[str, list[float]] = field(default_factory=dict)


def _mujoco_data(world: Executor) -> Any | None:
    """The MuJoCo ``MjData`` of a MuJoCo world, else None."""
    scene = getattr(world, "scene", None)
    data = getattr(scene, "data", None)
    return data if isinstance(data, mujoco.MjData) else None


def _reset_timers(data: Any) -> None:
    for timer in data.timer:
        timer.duration = 0.0
        timer.number = 0


def _profile(world: Executor) -> tuple[Profile, int]:
    """The evaluations of :data:`POSES` profiled; how many were feasible."""
    meter, profile = StepMeter(), Profile()
    scene = world.scene  # type: ignore[attr-defined]
    scene.step = meter.wrap(scene.step)
    data = _mujoco_data(world)
    feasible = 0
    for roll, dx, dy in POSES:
        pose = top_grasp_pose(world, roll=roll, offset=(dx, dy))  # type: ignore[arg-type]
        meter.steps, meter.seconds = 0, 0.0
        if data is not None:
            _reset_timers(data)
        start = time.perf_counter()
        if not world.execute(pose).feasible:
            continue
        profile.wall.append(time.perf_counter() - start)
        feasible += 1
        profile.steps.append(meter.steps)
        profile.physics.append(meter.seconds)
        if data is not None:
            for name, timer in MUJOCO_PHASES.items():
                count = max(int(data.timer[timer].number), 1)
                profile.phases.setdefault(name, []).append(data.timer[timer].duration / count)
    return profile, feasible


def _median_lift(world: Executor) -> tuple[float, int]:
    """Median wall time of the lift tests of :data:`POSES` and how many held."""
    times, held = [], 0
    for roll, dx, dy in POSES:
        pose = top_grasp_pose(world, roll=roll, offset=(dx, dy))  # type: ignore[arg-type]
        start = time.perf_counter()
        held += world.lift(pose).success
        times.append(time.perf_counter() - start)
    return statistics.median(times), held


def _median(values: list[float] | list[int]) -> float:
    return float(statistics.median(values)) if values else math.nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    args = parser.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, load average {os.getloadavg()[0]:.1f}; "
          f"{len(POSES)} top poses per object")
    print("| object | hand | engine | evaluation (ms) | lift test (ms) | feasible | "
          "lifts held |")
    print("|---|---|---|---|---|---|---|")
    profiles: dict[tuple[str, str, str], tuple[Profile, float]] = {}
    for mount in MOUNTS:
        for name in OBJECTS:
            medians = {}
            for engine in ENGINES:
                world = build_world(WorldSpec(ObjectSpec(name, ycb_dir=args.ycb_dir),
                                              RobotSpec(mount=mount),  # type: ignore[arg-type]
                                              engine=engine))  # type: ignore[arg-type]
                try:
                    profile, feasible = _profile(world)
                    lift, held = _median_lift(world)
                    time_step = float(world.scene.physics.time_step)  # type: ignore[attr-defined]
                finally:
                    world.close()
                evaluation = _median(profile.wall)
                medians[engine] = (evaluation, lift)
                profiles[name, mount, engine] = (profile, time_step)
                print(f"| {name} | {mount} | {engine} | {1e3 * evaluation:.1f} | "
                      f"{1e3 * lift:.1f} | {feasible}/{len(POSES)} | {held}/{len(POSES)} |")
            bullet, mujoco_ = medians["pybullet"], medians["mujoco"]
            print(f"| {name} | {mount} | ratio PyBullet/MuJoCo | {bullet[0] / mujoco_[0]:.2f}x | "
                  f"{bullet[1] / mujoco_[1]:.2f}x | | |")
    print()
    print("Where a feasible evaluation's time goes (medians over the feasible poses): physics "
          "steps, their time, everything else, the time a step and a simulated second of "
          "steps; MuJoCo's collision and constraint phases of a step from its own timers.")
    print()
    print("| object | hand | engine | step (ms) | steps | physics (ms) | rest (ms) | "
          "µs a step | ms a simulated second | collision / constraint (µs a step) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (name, mount, engine), (profile, time_step) in profiles.items():
        per_step = [s / n for s, n in zip(profile.physics, profile.steps, strict=True) if n]
        rest = [w - s for w, s in zip(profile.wall, profile.physics, strict=True)]
        phases = " / ".join(f"{1e6 * _median(profile.phases[p]):.1f}" for p in MUJOCO_PHASES
                            ) if profile.phases else "–"
        print(f"| {name} | {mount} | {engine} | {1e3 * time_step:.2f} | "
              f"{_median(profile.steps):.0f} | {1e3 * _median(profile.physics):.1f} | "
              f"{1e3 * _median(rest):.1f} | {1e6 * _median(per_step):.1f} | "
              f"{1e3 * _median(per_step) / time_step:.1f} | {phases} |")


if __name__ == "__main__":
    main()
