"""The simulator as a robot: its report, turned back into contacts by the robot side, scores
exactly as the simulator's own tactile outcome, and the same loop runs on both."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from graspbo.executor import Executor
from graspbo.grasp import DEFAULT_CONE_EDGES, DEFAULT_FRICTION, QualityWeights
from graspbo.objective import PoseSpace, make_evaluation
from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
from graspbo.robot import ReportingRobot, report_to_outcome
from graspbo.sim import SimExecutor
from graspbo.sim.executor import top_grasp_pose
from graspbo.store import RunStore

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
from simulated_robot import SimulatedRobot

EVALUATE = make_evaluation("gr", QualityWeights(0.25, 0.25, 0.25, 0.25))


@pytest.fixture(scope="module")
def executor():
    with SimExecutor.build("mustard_bottle", sensing="tactile", seed=1) as opened:
        yield opened


def _poses(executor: SimExecutor) -> list:
    space = PoseSpace(*executor.object_bounds, executor.object_center,
                      finger_length=executor.finger_length)
    rng = np.random.default_rng(4)
    poses = [top_grasp_pose(executor, roll=roll) for roll in (0.0, 0.7, 2.1)]
    return poses + [space.decode(space.space.from_unit(rng.random(4))) for _ in range(12)]


def test_the_simulator_implements_the_executor_contract(executor) -> None:
    assert isinstance(executor, Executor)
    pose = top_grasp_pose(executor, gap=0.01)
    assert executor.check(pose) is None
    assert executor.check_many([pose, pose]) == [None, None]


def test_report_contacts_equal_the_simulated_sensor_contacts(executor) -> None:
    robot = SimulatedRobot(executor)
    with_contacts = 0
    for pose in _poses(executor):
        report = robot.execute(pose)
        simulated = executor.execute(pose)
        rebuilt = report_to_outcome(report, layout=robot.layout, n_fingers=3,
                                    object_center=executor.object_center,
                                    torque_scale=executor.torque_scale)
        assert len(rebuilt.contacts) == len(simulated.tactile_contacts)
        for mine, theirs in zip(rebuilt.contacts, simulated.tactile_contacts, strict=True):
            assert mine.finger == theirs.finger
            np.testing.assert_allclose(mine.position, theirs.position, atol=1e-12)
            np.testing.assert_allclose(mine.normal, theirs.normal, atol=1e-12)
            assert mine.force == pytest.approx(theirs.force, rel=1e-12)
        if simulated.tactile_contacts:
            with_contacts += 1
            # Analytic patch Jacobians moved to the contact vs PyBullet's at the contact.
            np.testing.assert_allclose(rebuilt.hand_jacobian, simulated.tactile_jacobian,
                                       atol=1e-6)
        mine, theirs = EVALUATE(rebuilt), EVALUATE(simulated)
        assert (mine.Q_c, mine.Q_f, mine.n_c, mine.n_j) == (theirs.Q_c, theirs.Q_f, theirs.n_c,
                                                            theirs.n_j)
        assert mine.y == pytest.approx(theirs.y, abs=1e-6)
    assert with_contacts >= 3


def test_the_loop_runs_the_same_on_the_simulator_and_on_its_reports(executor, tmp_path) -> None:
    config = OptimizeConfig(object="mustard_bottle", mode="free", n_init=6, iterations=0,
                            optimizer="sobol", sensing="tactile", seed=2, lift_best=False)
    robot = SimulatedRobot(executor)
    adapter = ReportingRobot(
        lambda pose, lift: robot.execute(pose, lift=lift),
        bounds_lower=executor.object_bounds[0], bounds_upper=executor.object_bounds[1],
        center=executor.object_center, layout=robot.layout,
        torque_scale=executor.torque_scale, check=executor.check,
        sweep=executor.closing_reaches, start=executor.starts_in_object,
        references=executor.metric_references(DEFAULT_FRICTION, DEFAULT_CONE_EDGES),
    )
    with RunStore(tmp_path / "runs.db") as store:
        direct = run_loop(GraspProblem(config, executor=executor), store, "simulator")
        reported = run_loop(GraspProblem(config, executor=adapter), store, "reports")
    assert [t.x for t in reported.trials] == [t.x for t in direct.trials]
    np.testing.assert_allclose([t.y for t in reported.trials], [t.y for t in direct.trials],
                               atol=1e-6)


def test_a_robot_without_a_start_test_starts_every_pose_clear_and_one_with_it_says_its_own(
        executor) -> None:
    poses = [*_poses(executor), top_grasp_pose(executor, gap=-0.03)]  # the last pushed in
    plain = ReportingRobot(lambda pose, lift: None,  # type: ignore[arg-type, return-value]
                           bounds_lower=executor.object_bounds[0],
                           bounds_upper=executor.object_bounds[1], center=executor.object_center)
    assert not plain.starts_in_object(poses).any()
    assert executor.starts_in_object(poses)[-1]
    started = ReportingRobot(lambda pose, lift: None,  # type: ignore[arg-type, return-value]
                             bounds_lower=executor.object_bounds[0],
                             bounds_upper=executor.object_bounds[1],
                             center=executor.object_center, start=executor.starts_in_object)
    np.testing.assert_array_equal(started.starts_in_object(poses),
                                  executor.starts_in_object(poses))


def test_a_robot_without_a_sweep_lets_every_pose_reach_and_one_with_it_says_its_own(
        executor) -> None:
    poses = _poses(executor)
    plain = ReportingRobot(lambda pose, lift: None,  # type: ignore[arg-type, return-value]
                           bounds_lower=executor.object_bounds[0],
                           bounds_upper=executor.object_bounds[1], center=executor.object_center)
    assert plain.closing_reaches(poses).all()
    swept = ReportingRobot(lambda pose, lift: None,  # type: ignore[arg-type, return-value]
                           bounds_lower=executor.object_bounds[0],
                           bounds_upper=executor.object_bounds[1], center=executor.object_center,
                           sweep=executor.closing_reaches)
    verdicts = swept.closing_reaches(poses)
    np.testing.assert_array_equal(verdicts, executor.closing_reaches(poses))
    assert verdicts[:3].all()  # the top grasps reach the bottle
