"""The gate's start check in both engines: an open hand pushed into the box starts inside it,
one above it does not, and the verdict is the execution's own count of colliding links."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.executor import StartQueries
from graspbo.outcome import GraspPose
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, WorldSpec, build_world


@pytest.fixture(params=["pybullet", "mujoco"])
def world(request: pytest.FixtureRequest, objects: dict[str, Path]) -> Iterator[StartQueries]:
    executor = build_world(WorldSpec(ObjectSpec(str(objects["box"])), engine=request.param))
    try:
        assert isinstance(executor, StartQueries)
        yield executor
    finally:
        executor.close()


def test_a_palm_pushed_into_the_box_starts_inside_and_one_above_it_does_not(world) -> None:
    inside = top_grasp_pose(world, gap=-0.02)  # the palm 20 mm below the box's top
    above = top_grasp_pose(world, gap=0.03)
    assert world.starts_in_object([inside, above]).tolist() == [True, False]


def test_the_start_verdict_is_the_executions_count_of_colliding_links(world) -> None:
    rng = np.random.default_rng(11)
    poses = []
    for _ in range(12):
        top = top_grasp_pose(world, gap=float(rng.uniform(-0.03, 0.05)),
                             roll=float(rng.uniform(-3, 3)),
                             offset=tuple(rng.uniform(-0.05, 0.05, 2)))
        poses.append(GraspPose(position=top.position, orientation=top.orientation))
    verdicts = world.starts_in_object(poses)
    assert 0 < verdicts.sum() < len(poses)  # the sample has both verdicts
    for pose, inside in zip(poses, verdicts, strict=True):
        outcome = world.execute(pose)
        if outcome.feasible:
            assert inside == (outcome.n_colliding_links > 0), pose
