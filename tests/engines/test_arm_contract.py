"""The executor contract of the hand on the arm, one test body run in both engines: the same
KUKA iiwa URDF, the same capability map and IK, each engine's own collision verdicts."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.executor import Executor, StartQueries
from graspbo.grasp.metrics import force_closure
from graspbo.outcome import GraspPose
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

# Every test drives the arm, with the default capability map built once per session (seconds).
pytestmark = pytest.mark.slow

ENGINES = ("pybullet", "mujoco")
#: Palm poses (position, quaternion x, y, z, w) around the real chips can, each infeasible for
#: one reason of the gate or the arm mount (found on random poses, where the two engines gave
#: the same reason for all 150).
INFEASIBLE = {
    "outside_capability_map": ([0.007, 0.265, 0.048], [-0.752, 0.522, 0.257, -0.31]),
    "workbench_collision": ([-0.118, -0.083, 0.043], [-0.335, -0.895, -0.294, 0.009]),
    "no_ik": ([-0.145, 0.134, 0.308], [0.04, 0.016, -0.835, 0.549]),
    "self_collision": ([0.193, -0.164, 0.304], [-0.642, -0.249, 0.022, -0.725]),
    "arm_collision": ([0.165, 0.154, 0.337], [-0.644, -0.244, -0.725, 0.005]),
    "approach_collision": ([0.125, -0.184, 0.221], [-0.21, 0.086, -0.305, 0.925]),
}


@pytest.fixture(scope="module", params=ENGINES)
def arm_world(request: pytest.FixtureRequest, ycb_dir: Path) -> Iterator[Executor]:
    """The hand on the arm beside the real chips can, in one engine."""
    world = build_world(WorldSpec(ObjectSpec("chips_can", ycb_dir=str(ycb_dir)),
                                  RobotSpec(mount="arm"), engine=request.param))
    yield world
    world.close()


def _top(world: Executor, **kwargs: float) -> GraspPose:
    return top_grasp_pose(world, **kwargs)  # type: ignore[arg-type]


def test_a_reachable_top_grasp_is_feasible_in_force_closure_and_lifts(
        arm_world: Executor) -> None:
    pose = _top(arm_world, roll=0.4)
    assert arm_world.check(pose) is None
    outcome = arm_world.execute(pose)
    assert outcome.feasible and outcome.failure is None and outcome.n_colliding_links == 0
    assert sorted(c.finger for c in outcome.true_contacts) == [0, 1, 2]
    assert force_closure(outcome.true_contacts, mu=0.5, center=arm_world.object_center,
                         torque_scale=outcome.torque_scale)
    result = arm_world.lift(pose)
    assert result.success, result
    assert result.rise == pytest.approx(0.10, abs=0.01) and result.slip < 0.005


@pytest.mark.parametrize("reason", sorted(INFEASIBLE))
def test_an_infeasible_pose_gives_the_same_reason(arm_world: Executor, reason: str) -> None:
    position, quaternion = INFEASIBLE[reason]
    orientation = np.array(quaternion) / np.linalg.norm(quaternion)
    pose = GraspPose(position=position, orientation=orientation)
    assert arm_world.check_many([pose]) == [reason]
    outcome = arm_world.execute(pose)
    assert not outcome.feasible and outcome.infeasible_reason == reason
    assert arm_world.lift(pose).reason == reason


def _boundary(world: Executor, inside: GraspPose, outside: GraspPose,
              tolerance: float = 5e-4) -> GraspPose:
    """A feasible pose within ``tolerance`` of infeasible ones, on the segment from ``inside``
    (feasible) to ``outside`` (not), found by bisection of the palm position."""
    low, high = inside.position, outside.position
    while np.linalg.norm(high - low) > tolerance:
        middle = (low + high) / 2.0
        if world.check(GraspPose(position=middle, orientation=inside.orientation)) is None:
            low = middle
        else:
            high = middle
    return GraspPose(position=low, orientation=inside.orientation)


def test_reach_counts_the_placements_where_the_check_still_accepts_the_pose(
        arm_world: Executor) -> None:
    """Without placement errors a pose is reached at every placement or at none, as its own
    check says; with them, a pose on the edge of what the check accepts is reached at some of
    20 placements and not at others, and one well inside at all."""
    from graspbo.sim.perturbable import PerturbableExecutor
    from graspbo.world import PerturbationSpec, perturbed_view

    assert isinstance(arm_world, PerturbableExecutor)
    # 20 mm above the can: at 10 mm MuJoCo's approach touches the can at one placement in 40
    inside = _top(arm_world, roll=0.4, gap=0.02)
    position, quaternion = INFEASIBLE["no_ik"]
    unreachable = GraspPose(position=position,
                            orientation=np.array(quaternion) / np.linalg.norm(quaternion))
    still = perturbed_view(arm_world, PerturbationSpec(position_error=0.0, yaw_error=0.0),
                           seed=3)
    assert still.reachable(inside, range(1, 6)) == 5
    assert still.reachable(unreachable, range(1, 6)) == 0
    view = perturbed_view(arm_world, PerturbationSpec(), seed=3)
    assert view.reachable(inside, range(1, 21)) == 20
    beyond = GraspPose(position=inside.position + np.array([0.0, 1.0, 0.0]),
                       orientation=inside.orientation)
    assert arm_world.check(beyond) is not None
    edge = _boundary(arm_world, inside, beyond)
    assert 0 < view.reachable(edge, range(1, 21)) < 20


def test_a_top_grasp_pushed_into_the_can_is_not_a_clear_start_on_the_arm(
        arm_world: Executor) -> None:
    assert isinstance(arm_world, StartQueries)
    clear, pushed = _top(arm_world, roll=0.4), _top(arm_world, roll=0.4, gap=-0.02)
    assert arm_world.starts_in_object([clear]).tolist() == [False]
    # the gate's arm either refuses the pushed pose or starts it inside the can, as executed
    inside = bool(arm_world.starts_in_object([pushed])[0])
    reason = arm_world.check(pushed)
    assert inside or reason is not None
    if reason is None:
        assert arm_world.execute(pushed).n_colliding_links > 0
