"""The gate asks the executor's start and closing sweep of the poses its feasibility check
accepts."""

from __future__ import annotations

import numpy as np

from graspbo.executor import ClosingQueries, StartQueries
from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.problem import make_optimizer


def _problem(executor) -> GraspProblem:
    config = OptimizeConfig(object="analytic", mode="free", n_init=6, iterations=4, seed=1)
    return GraspProblem(config, executor=executor)


def test_a_pose_is_accepted_when_the_check_passes_and_the_closing_reaches(
        sweeping_executor) -> None:
    executor = sweeping_executor
    assert isinstance(executor, ClosingQueries)
    problem = _problem(executor)
    points = problem.pose_space.space.from_unit(np.random.default_rng(0).random((64, 4)))
    poses = problem.decode_many(points)
    checked = np.array([executor.check(pose) is None for pose in poses])
    reaches = np.array([pose.position[2] < executor.reach_height for pose in poses])
    np.testing.assert_array_equal(problem.feasible(points), checked & reaches)
    # only the poses the check accepted were swept
    np.testing.assert_allclose(np.array(executor.swept),
                               np.array([pose.position for pose in poses])[checked])
    assert checked.any() and (checked & ~reaches).any()


def test_the_search_never_executes_a_pose_whose_closing_misses(sweeping_executor) -> None:
    executor = sweeping_executor
    problem = _problem(executor)
    optimizer = make_optimizer(problem.config.search, problem.pose_space, problem)
    for _ in range(problem.config.search.n_init + problem.config.search.iterations):
        x = optimizer.ask()
        point = problem.evaluate(x)
        assert point.pose.position[2] < executor.reach_height and executor.check(point.pose) is None
        optimizer.tell(x, point.evaluation.y)


def test_an_executor_without_a_sweep_is_gated_by_its_check_alone(analytic_executor) -> None:
    problem = _problem(analytic_executor)
    points = problem.pose_space.space.from_unit(np.random.default_rng(0).random((16, 4)))
    assert problem.feasible(points).all()  # the plain stand-in accepts every pose


def test_a_pose_whose_open_hand_starts_inside_the_object_is_rejected(starting_executor) -> None:
    executor = starting_executor
    assert isinstance(executor, StartQueries)
    problem = _problem(executor)
    points = problem.pose_space.space.from_unit(np.random.default_rng(3).random((96, 4)))
    poses = problem.decode_many(points)
    checked = np.array([executor.check(pose) is None for pose in poses])
    heights = np.array([pose.position[2] for pose in poses])
    clear = heights >= executor.inside_height
    reaches = heights < executor.reach_height
    np.testing.assert_array_equal(problem.feasible(points), checked & clear & reaches)
    # asked of the poses the check accepted; swept only those that start clear
    np.testing.assert_allclose(np.array(executor.started),
                               np.array([pose.position for pose in poses])[checked])
    np.testing.assert_allclose(np.array(executor.swept),
                               np.array([pose.position for pose in poses])[checked & clear])
    assert (checked & ~clear).any() and (checked & clear & reaches).any()


def test_the_search_never_executes_a_pose_that_starts_inside(starting_executor) -> None:
    executor = starting_executor
    problem = _problem(executor)
    optimizer = make_optimizer(problem.config.search, problem.pose_space, problem)
    for _ in range(problem.config.search.n_init + problem.config.search.iterations):
        point = problem.evaluate(optimizer.ask())
        assert executor.inside_height <= point.pose.position[2] < executor.reach_height
