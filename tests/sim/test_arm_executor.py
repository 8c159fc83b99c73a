"""Grasps with the hand on the arm: the real YCB mustard bottle, closed and lifted by the arm."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from graspbo.objective import make_evaluation
from graspbo.objective.pose_space import aim_orientation
from graspbo.outcome import INFEASIBLE_REASONS, GraspPose
from graspbo.sim.arm.capability_map import CapabilitySpec
from graspbo.sim.executor import SimExecutor, top_grasp_pose
from graspbo.sim.mounts import ArmMount, pose_frame
from graspbo.transforms import matrix_to_quaternion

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


def test_a_hand_deep_in_the_table_is_rejected_without_an_ik_search(
        executor: SimExecutor, monkeypatch: pytest.MonkeyPatch) -> None:
    gate = executor.mount.gate
    down = top_grasp_pose(executor).orientation
    sunk = GraspPose(position=[0.2, -0.15, -0.03], orientation=down)

    def no_search(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("the IK was searched for a hand inside the table")

    monkeypatch.setattr(gate.arm, "ik_solutions", no_search)
    result = gate.check(pose_frame(sunk))
    assert not result.feasible and result.reason == "workbench_collision"


def test_the_hand_only_workbench_test_changes_no_verdict(
        executor: SimExecutor, monkeypatch: pytest.MonkeyPatch) -> None:
    """Over poses spread through the box around the object, down to the table, the gate
    accepts exactly the poses it accepts without its hand-only workbench test."""
    gate = executor.mount.gate
    rng = np.random.default_rng(11)
    low, high = (np.asarray(bound) for bound in executor.object_bounds)
    positions = rng.uniform(low - 0.06, high + 0.06, size=(40, 3))
    orientations = aim_orientation(positions, executor.object_center,
                                   rng.uniform(-np.pi, np.pi, size=40))
    frames = [pose_frame(GraspPose(position=position, orientation=orientation))
              for position, orientation in zip(positions, orientations, strict=True)]
    with_test = [gate.check(frame).feasible for frame in frames]
    monkeypatch.setattr(gate, "_hand_sinks_into_workbench_at", lambda frame: False)
    without = [gate.check(frame).feasible for frame in frames]
    assert with_test == without
    assert 0 < sum(with_test) < len(frames)


def _hand_points(gate) -> np.ndarray:
    """World positions of the hand's base and link frames."""
    client = gate.arm.client
    points = [p.getBasePositionAndOrientation(gate.hand, physicsClientId=client)[0]]
    points += [p.getLinkState(gate.hand, link, physicsClientId=client)[4]
               for link in range(p.getNumJoints(gate.hand, physicsClientId=client))]
    return np.array(points)


def test_an_ik_solution_moves_no_point_of_the_hand_farther_than_the_slack(
        executor: SimExecutor) -> None:
    """The bound the hand-only workbench test relies on, from reachable poses with the IK
    error the arm's tolerances allow."""
    gate = executor.mount.gate
    rng = np.random.default_rng(5)
    centre = np.asarray(executor.object_center)
    checked = 0
    for position in centre + rng.uniform(-0.12, 0.12, size=(30, 3)) + [0, 0, 0.08]:
        frame = pose_frame(GraspPose(position=position, orientation=aim_orientation(
            position, centre, rng.uniform(-np.pi, np.pi))))
        result = gate.check(frame)
        if result.solution is None:
            continue
        gate.arm.set_joints(result.solution.q)
        gate.place_hand()
        reached = _hand_points(gate)
        p.resetBasePositionAndOrientation(gate.hand, frame[:3, 3].tolist(),
                                          matrix_to_quaternion(frame[:3, :3]).tolist(),
                                          physicsClientId=gate.arm.client)
        exact = _hand_points(gate)
        assert np.linalg.norm(reached - exact, axis=1).max() <= gate.ik_slack
        checked += 1
    assert checked >= 5
