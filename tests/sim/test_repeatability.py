"""An evaluation does not depend on the evaluations before it, on the mug's V-HACD compound too."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import qmc

from graspbo.objective import PoseSpace, make_evaluation
from graspbo.sim import SimExecutor

# poses of the mug's pose space (Sobol, seed 3) that touch it; before the contact manifolds
# were dropped on restore, three of them scored differently on a second visit
POSES = (15, 113, 136, 190, 215)


@pytest.mark.slow
def test_mug_outcomes_repeat_in_any_order(ycb_dir):
    evaluate = make_evaluation("gr")
    with SimExecutor.build("ycb_mug", ycb_dir=ycb_dir) as executor:
        lower, upper = executor.object_bounds
        space = PoseSpace(lower, upper, executor.object_center,
                          finger_length=executor.hand_spec.finger_length)
        points = space.space.from_unit(qmc.Sobol(4, seed=3).random(256))[list(POSES)]
        forward = [evaluate(executor.execute(space.decode(x))).y for x in points]
        backward = [evaluate(executor.execute(space.decode(x))).y for x in points[::-1]]
    assert max(forward) > 0.1  # real grasps, not empty closings
    np.testing.assert_array_equal(forward, backward[::-1])
