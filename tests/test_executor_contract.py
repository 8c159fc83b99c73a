"""The executor contract: what every executor does, what only some can (tested for), and the
parts written once."""

from __future__ import annotations

import numpy as np

from graspbo.executor import Executor, Renders, SurfaceQueries, check_each, lift_of
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult
from graspbo.robot import RobotReport
from graspbo.robot.adapter import ReportingRobot
from graspbo.world import ObjectSpec, WorldSpec, build_world

CENTER = np.array([0.0, 0.0, 0.05])


def _robot() -> ReportingRobot:
    def driver(pose: GraspPose, lift: bool) -> RobotReport:
        raise AssertionError("not executed here")

    return ReportingRobot(driver, bounds_lower=[-0.03, -0.03, 0.0],
                          bounds_upper=[0.03, 0.03, 0.1], center=CENTER,
                          check=lambda pose: "outside_capability_map" if pose.position[2] > 1
                          else None)


def test_a_robot_executes_and_finds_the_surface_but_does_not_render():
    robot = _robot()
    assert isinstance(robot, Executor) and isinstance(robot, SurfaceQueries)
    assert not isinstance(robot, Renders)  # its pictures come from its own cameras


def test_the_simulator_has_every_capability():
    with build_world(WorldSpec(ObjectSpec("lego"))) as world:
        assert isinstance(world, Executor)
        assert isinstance(world, SurfaceQueries) and isinstance(world, Renders)


def test_check_each_asks_the_check_of_every_pose_in_order():
    robot = _robot()
    low, high = GraspPose([0, 0, 0.2], [0, 0, 0, 1]), GraspPose([0, 0, 2.0], [0, 0, 0, 1])
    assert check_each(robot, [low, high, low]) == [None, "outside_capability_map", None]
    assert robot.check_many([high]) == ["outside_capability_map"]


def test_lift_of_an_execution_is_its_lift_or_why_there_was_none():
    lifted = LiftResult(success=True, rise=0.1, slip=0.0)
    assert lift_of(GraspOutcome(feasible=True, lift=lifted), unreported="x") is lifted
    blocked = GraspOutcome(feasible=False, infeasible_reason="no_ik")
    assert lift_of(blocked, unreported="x") == LiftResult(False, 0.0, 0.0, "no_ik")
    failed = GraspOutcome(feasible=True, failure="physics_nan")
    assert lift_of(failed, unreported="x").reason == "physics_nan"
    assert lift_of(GraspOutcome(feasible=True), unreported="collision").reason == "collision"
