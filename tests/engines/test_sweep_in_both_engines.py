"""The gate's closing sweep in both engines: a palm raised off the box stops reaching it once,
and a pose the sweep rejects touches nothing when it is executed."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.executor import ClosingQueries
from graspbo.outcome import GraspPose
from graspbo.sim.closing_sweep import SWEEP_RESOLUTION
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, WorldSpec, build_world

#: Gaps of the palm above the box's top, metres (CLASH's fingers are 95 mm long).
GAPS = np.linspace(0.0, 0.12, 13)


@pytest.fixture(params=["pybullet", "mujoco"])
def world(request: pytest.FixtureRequest, objects: dict[str, Path]) -> Iterator[ClosingQueries]:
    executor = build_world(WorldSpec(ObjectSpec(str(objects["box"])), engine=request.param))
    try:
        assert isinstance(executor, ClosingQueries)
        yield executor
    finally:
        executor.close()


def test_a_rising_palm_stops_reaching_the_box_once_and_for_good(world) -> None:
    poses = [top_grasp_pose(world, gap=float(gap)) for gap in GAPS]
    reaches = world.closing_reaches(poses)
    assert reaches[0] and not reaches[-1]
    first_miss = int(np.argmin(reaches))
    assert not reaches[first_miss:].any()  # one switch: True ... True, False ... False
    # closing, the fingers pass straight down (95 mm, deeper than the open preshape's 83 mm):
    # the last palm that reaches lies between the two depths and the resolution of the top
    spec = world.hand_spec
    assert spec.open_reach <= GAPS[first_miss - 1] < spec.finger_length + SWEEP_RESOLUTION


def _touches(outcome) -> bool:
    return bool(outcome.true_contacts) or bool(outcome.colliding_links)


def test_a_pose_the_sweep_rejects_touches_nothing(world) -> None:
    rng = np.random.default_rng(7)
    poses = []
    for _ in range(16):
        top = top_grasp_pose(world, gap=float(rng.uniform(0.0, 0.1)), roll=rng.uniform(-3, 3),
                             offset=tuple(rng.uniform(-0.08, 0.08, 2)))
        poses.append(GraspPose(position=top.position, orientation=top.orientation))
    reaches = world.closing_reaches(poses)
    assert 0 < reaches.sum() < len(poses)  # the sample has both verdicts
    for pose, reached in zip(poses, reaches, strict=True):
        outcome = world.execute(pose)
        if not reached:
            assert outcome.feasible and not _touches(outcome), pose
