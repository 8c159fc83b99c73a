"""Benchmark of the PyBullet grasp simulation: wall time of one evaluation and of one lift test.

Prints a markdown table with one row per benchmark case (medians; the machine is noted).
Each case is a function returning a row (or ``None`` when it does not apply to the robot: the
arm's rows for a robot without an arm), collected in :data:`ROWS`, so further modes can add
rows. ``--robot`` (a built-in robot or a robot description file; default the paper's CLASH on
the KUKA iiwa) is the robot of every row. Usage::

    OMP_NUM_THREADS=1 python bench/sim.py [--ycb-dir DIR] [--evaluations 20] [--lifts 3]
        [--robot NAME|FILE.toml]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet as p

from grasp_peers.machine import cpu_model  # bench/ is on sys.path when run as a script
from graspbo.outcome import GraspPose
from graspbo.robots import DEFAULT_ROBOT, describe_robot
from graspbo.sim.executor import MountKind, SimExecutor, top_grasp_pose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

Row = dict[str, str]
RowFunction = Callable[[argparse.Namespace], Row | None]

DEFAULT_YCB = Path(__file__).resolve().parents[2] / "shared" / "ycb"


def _grasp_row(mode: MountKind, case: str, name: str,
               pose: Callable[[SimExecutor], GraspPose]) -> RowFunction:
    """A row timing the executor of ``mode`` on object ``name`` at the pose ``pose`` picks, with
    the robot ``args.robot`` (none in arm mode for a robot without an arm)."""

    def row(args: argparse.Namespace) -> Row | None:
        if mode == "arm" and not has_arm(args.robot):
            return None
        start = time.perf_counter()
        executor = build_world(WorldSpec(ObjectSpec(name, ycb_dir=str(args.ycb_dir)),
                                         RobotSpec(name=args.robot, mount=mode)))
        assert isinstance(executor, SimExecutor)  # an unperturbed world: the simulator's own
        with executor:
            build = time.perf_counter() - start
            grasp = pose(executor)
            evaluations = [executor.execute(grasp) for _ in range(args.evaluations)]
            lifts = [executor.execute(grasp, lift=True) for _ in range(args.lifts)]
        evaluation = statistics.median(o.wall_time for o in evaluations)
        lift = statistics.median(o.wall_time for o in lifts)
        outcome = lifts[-1]
        return {
            "case": f"{case}, {executor.scene.model.label}",
            "world build s": f"{build:.2f}",
            "evaluation ms": f"{1e3 * evaluation:.1f}",
            "evaluations/s": f"{1.0 / evaluation:.1f}",
            "lift test s": f"{lift:.3f}",
            "fingertip contact points": str(outcome.n_fingertip_contacts),
            "lifted": "yes" if outcome.lift is not None and outcome.lift.success else "no",
        }

    return row


def _free_hand_row(name: str, pose: Callable[[SimExecutor], GraspPose]) -> RowFunction:
    return _grasp_row("free", "free hand", name, pose)


ROWS: list[RowFunction] = [
    _free_hand_row("chips_can", lambda e: top_grasp_pose(e, gap=0.01)),
    _free_hand_row("mustard_bottle", lambda e: top_grasp_pose(e, gap=0.02, roll=np.pi / 2)),
    _free_hand_row("ycb_mug", lambda e: top_grasp_pose(e, gap=0.03, roll=np.pi / 2)),
    _free_hand_row("power_drill",
                   lambda e: top_grasp_pose(e, gap=0.035, offset=(0.015, -0.02))),
    _free_hand_row("lego_duplo", lambda e: top_grasp_pose(e, gap=0.073, roll=np.pi / 2)),
]



def has_arm(robot: str) -> bool:
    """Whether ``robot`` (a built-in name or a description file) has an arm."""
    return describe_robot(robot).arm is not None


def _capability_map_row(args: argparse.Namespace) -> Row | None:
    import tempfile

    from graspbo.sim.arm.capability_cache import capability_map_for
    from graspbo.sim.arm.capability_map import CapabilitySpec
    from graspbo.sim.robot_parts import robot_arm, robot_hand
    from graspbo.sim.world import TableSpec

    if not has_arm(args.robot):
        return None
    description = describe_robot(args.robot)  # the arm and palm the arm mode's worlds build
    spec = CapabilitySpec()
    with tempfile.TemporaryDirectory() as directory:  # a fresh build, not a cache hit
        built = capability_map_for(robot_arm(description), TableSpec(),
                                   robot_hand(description).palm_size[2], spec,
                                   directory=directory)
    return {
        "case": (f"arm: capability map build ({100 * spec.voxel_size:.0f} cm, "
                 f"{spec.n_directions} dir x {spec.n_rolls} roll, "
                 f"{spec.n_samples / 1e6:.0f}M FK samples)"),
        "world build s": f"{built.build_seconds:.2f}", "evaluation ms": "-",
        "evaluations/s": "-", "lift test s": "-", "fingertip contact points": "-", "lifted": "-",
    }


def _arm_row(name: str, pose: Callable[[SimExecutor], GraspPose]) -> RowFunction:
    return _grasp_row("arm", "arm (gate, IK, approach, closing)", name, pose)


ROWS += [
    _capability_map_row,
    _arm_row("mustard_bottle", lambda e: top_grasp_pose(e, gap=0.02, roll=np.pi / 2)),
    _arm_row("chips_can", lambda e: top_grasp_pose(e, gap=0.01)),
]


def _machine() -> str:
    cpu = cpu_model()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"{cpu}, {os.cpu_count()} cores, load average {load:.2f}, "
            f"Python {platform.python_version()}, PyBullet API {p.getAPIVersion()}")


def _table(rows: list[Row]) -> str:
    columns = list(rows[0])
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(row[c] for c in columns) + " |" for row in rows]
    return "\n".join(lines)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line (an unknown robot or an invalid description: one line, exit 2)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ycb-dir", type=Path,
                        default=Path(os.environ.get("GRASPBO_YCB_DIR", DEFAULT_YCB)))
    parser.add_argument("--evaluations", type=int, default=20)
    parser.add_argument("--lifts", type=int, default=3)
    parser.add_argument("--robot", default=DEFAULT_ROBOT,
                        help="a built-in robot (graspbo robots list) or a robot description "
                             f"file (default {DEFAULT_ROBOT})")
    args = parser.parse_args(argv)
    try:
        RobotSpec(name=args.robot, mount="free")
    except ValueError as error:
        parser.error(str(error))
    return args


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    rows = [row for row in (case(args) for case in ROWS) if row is not None]
    print(f"Machine: {_machine()}")
    if args.robot != DEFAULT_ROBOT:
        arm = "" if has_arm(args.robot) else " (no arm: the arm's rows are left out)"
        print(f"Robot: {args.robot}{arm}")
    print(f"Medians of {args.evaluations} evaluations and {args.lifts} lift tests per row "
          "(one process, one core).\n")
    print(_table(rows))


if __name__ == "__main__":
    main()
