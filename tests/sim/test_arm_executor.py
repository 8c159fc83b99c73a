"""Grasps with the hand on the arm: the real YCB mustard bottle, closed and lifted by the arm."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.objective import make_evaluation
from graspbo.outcome import INFEASIBLE_REASONS, GraspPose
from graspbo.sim.arm.capability_map import CapabilitySpec
from graspbo.sim.executor import SimExecutor, top_grasp_pose
from graspbo.sim.mounts import ArmMount, pose_frame

# Every test drives the arm, with a capability map built for the module (seconds).
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def executor(ycb_dir: Path) -> Iterator[SimExecutor]:
    with SimExecutor.build("mustard_bottle", ArmMount(capability=CapabilitySpec.coarse()),
                           ycb_dir=ycb_dir) as arm_executor:
        yield arm_executor


def test_feasible_mustard_grasp_closes_and_lifts(executor: SimExecutor) -> None:
    pose = top_grasp_pose(executor, gap=0.02, roll=np.pi / 2)
    outcome = executor.execute(pose, lift=True)
    assert outcome.feasible and outcome.failure is None
    assert outcome.n_colliding_links == 0
    assert outcome.n_fingertip_contacts >= 2
    assert outcome.lift is not None and outcome.lift.success, outcome.lift
    assert outcome.lift.rise > 0.5 * executor.lift_settings.height
    # the arm did the lift: its palm ended raised by the lift height
    palm = executor.mount.arm.palm_frame()
    assert palm[2, 3] - pose.position[2] == pytest.approx(executor.lift_settings.height, abs=0.01)


def test_infeasible_poses_report_their_reason(executor: SimExecutor) -> None:
    down = top_grasp_pose(executor).orientation
    behind = GraspPose(position=[0.0, -1.05, 0.3], orientation=down)
    under = GraspPose(position=[0.2, -0.15, -0.03], orientation=down)
    outcomes = [executor.execute(pose) for pose in (behind, under)]
    assert [o.infeasible_reason for o in outcomes] == ["outside_capability_map",
                                                       "workbench_collision"]
    assert all(not o.feasible and o.infeasible_reason in INFEASIBLE_REASONS for o in outcomes)


def test_palm_inside_the_object_counts_its_links_and_closes(executor: SimExecutor) -> None:
    pose = top_grasp_pose(executor, gap=-0.005, roll=np.pi / 2)
    outcome = executor.execute(pose)
    assert outcome.feasible and outcome.colliding_links == ("palm",)
    assert np.abs(outcome.joint_angles - executor.hand_spec.preshape_angles).max() > 0.1
    evaluation = make_evaluation("ar")(outcome)
    assert evaluation.Q_f == 1.0 and evaluation.y > evaluation.y_simple


def test_arm_link_inside_the_object_is_infeasible(executor: SimExecutor) -> None:
    # Deep enough that the flange follows the palm into the bottle: the paper counts only hand
    # links in n_j, so an arm link there makes the pose infeasible.
    outcome = executor.execute(top_grasp_pose(executor, gap=-0.04, roll=np.pi / 2))
    assert not outcome.feasible and outcome.infeasible_reason == "arm_collision"


def test_same_pose_gives_the_same_outcome(executor: SimExecutor) -> None:
    pose = top_grasp_pose(executor, gap=0.02, roll=-np.pi / 2)
    first = executor.execute(pose)
    executor.execute(top_grasp_pose(executor, gap=0.05, roll=0.3))  # something in between
    second = executor.execute(pose)
    assert first.feasible == second.feasible
    np.testing.assert_array_equal(first.joint_angles, second.joint_angles)
    assert [c.link for c in first.contacts] == [c.link for c in second.contacts]
    np.testing.assert_array_equal([c.force for c in first.contacts],
                                  [c.force for c in second.contacts])
    assert pose_frame(pose)[2, 2] == pytest.approx(-1.0)
