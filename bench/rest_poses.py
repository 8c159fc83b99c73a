"""Where each engine rests an object: placed by the same rule, and started from the other's rest.

Each object is placed by the world's rule (its box centred at the origin, its bottom on the
table) and settled, in PyBullet and in MuJoCo, free hand parked above it; the table gives how
far apart the two engines' rests are (the centre of mass in mm, the turn in degrees). Then each
engine starts the object from the other engine's rest (:class:`graspbo.world.ObjectSpec`'s
``rest``, what a run's cross-check does since the rest is shared) and the table gives how far it
settles from there. Objects: the five benchmark objects (YCB meshes with ``--ycb-dir``), the
first twenty of pybullet_data's ``random_urdfs`` (000 to 019, in numeric order, none skipped)
and pybullet_data's duck and teddy bear.

Run: ``.venv/bin/python bench/rest_poses.py [--ycb-dir DIR]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from dataclasses import replace
from pathlib import Path

import pybullet_data

from graspbo.executor import object_rest
from graspbo.outcome import RestPose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

BENCHMARK = ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo")
DATA = Path(pybullet_data.getDataPath())
PYBULLET_DATA = (*(str(DATA / "random_urdfs" / f"{i:03d}" / f"{i:03d}.urdf") for i in range(20)),
                 str(DATA / "duck_vhacd.urdf"), str(DATA / "teddy_vhacd.urdf"))


def apart(a: RestPose, b: RestPose) -> tuple[float, float]:
    """Distance between the centres of mass (mm) and the turn between the orientations
    (degrees) of two rests."""
    cosine = min(abs(sum(x * y for x, y in zip(a[3:], b[3:], strict=True))), 1.0)
    return 1000.0 * math.dist(a[:3], b[:3]), math.degrees(2.0 * math.acos(cosine))


def rest_in(spec: WorldSpec) -> RestPose:
    """The rest of the object of ``spec`` once its world is built (the object settled)."""
    world = build_world(spec)
    try:
        rest = object_rest(world)
    finally:
        world.close()
    assert rest is not None  # both engines' executors report it
    return rest


def row(obj: str, ycb_dir: str | None) -> str:
    """One table row: the placed rests apart, and each engine's rest from the other's."""
    placed = WorldSpec(ObjectSpec(obj, ycb_dir=ycb_dir), robot=RobotSpec(mount="free"))
    bullet = rest_in(placed)
    mujoco = rest_in(replace(placed, engine="mujoco"))
    from_bullet = rest_in(replace(placed, engine="mujoco",
                                  object=replace(placed.object, rest=bullet)))
    from_mujoco = rest_in(replace(placed, object=replace(placed.object, rest=mujoco)))
    cells = [apart(bullet, mujoco), apart(bullet, from_bullet), apart(mujoco, from_mujoco)]
    return (f"| {Path(obj).name} | "
            + " | ".join(f"{mm:.1f} mm, {degrees:.1f}°" for mm, degrees in cells) + " |")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR"))
    args = parser.parse_args(argv)
    start = time.perf_counter()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}; YCB meshes from {args.ycb_dir or 'none'}")
    print("| object | placed: PyBullet's rest to MuJoCo's | MuJoCo started from PyBullet's "
          "rest | PyBullet started from MuJoCo's rest |")
    print("|---|---|---|---|")
    for obj in (*BENCHMARK, *PYBULLET_DATA):
        print(row(obj, args.ycb_dir), flush=True)
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
