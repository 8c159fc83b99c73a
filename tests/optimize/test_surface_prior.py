"""The gated search's first poses are those within the open hand's reach of the object."""

from __future__ import annotations

import numpy as np
import pytest

from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.problem import make_optimizer


@pytest.mark.parametrize("reach", [0.06, 0.09])
def test_the_design_palms_lie_within_the_open_reach(analytic_executor, reach: float) -> None:
    # The stand-in's surface is its centre point, so a palm's gap is its distance to the
    # centre minus the reach; its finger length (0.095) sizes the box either way.
    analytic_executor.open_reach = reach
    config = OptimizeConfig(object="analytic", mode="free", n_init=8, iterations=0, seed=3)
    problem = GraspProblem(config, executor=analytic_executor)
    optimizer = make_optimizer(config.search, problem.pose_space, problem)
    points = np.array([optimizer.ask() for _ in range(config.search.n_init)])
    distances = np.array([np.linalg.norm(pose.position - analytic_executor.object_center)
                          for pose in problem.decode_many(points)])
    assert np.all(distances <= reach)
    np.testing.assert_allclose(problem.reach_gap(points), distances - reach, atol=1e-12)
    # Most of the box lies beyond the smaller reach: the prior, not the box, kept them close.
    low, high = problem.pose_space.space.lower[:3], problem.pose_space.space.upper[:3]
    corners = np.array(np.meshgrid(*zip(low, high, strict=True))).reshape(3, -1).T
    assert np.max(np.linalg.norm(corners - analytic_executor.object_center, axis=1)) > 0.1
