"""The lift test in MuJoCo: raise the weld's target straight up, hold, and judge.

The raising, holding and verdict are :func:`graspbo.sim.lift_test.raise_and_hold`'s: the palm
rises ``settings.height`` over ``settings.duration`` while the fingers keep their closure
command, then holds for ``settings.hold_time``.
"""

from __future__ import annotations

import numpy as np

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.outcome import GraspPose, LiftResult
from graspbo.sim.lift import LiftSettings
from graspbo.sim.lift_test import raise_and_hold


def lift_and_hold(scene: MujocoScene, pose: GraspPose, settings: LiftSettings,
                  lost_distance: float) -> LiftResult:
    """Raise the closed hand of ``pose`` by ``settings.height``, hold, and judge.

    Raises
    ------
    PhysicsFault
        The state became non-finite or the object was lost.
    """

    def move(fraction: float) -> None:
        scene.move_palm(pose.position + np.array([0.0, 0.0, settings.height * fraction]),
                        pose.orientation)

    return raise_and_hold(scene, move, settings, lost_distance,
                          touches_table=scene.object_touches_table,
                          touches_hand=scene.object_touches_hand)


__all__ = ["lift_and_hold"]
