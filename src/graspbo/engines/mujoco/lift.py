"""The lift test in MuJoCo: the mount's palm motion, then hold and judge.

The raising, holding and verdict are :func:`graspbo.sim.lift_test.raise_and_hold`'s: the palm
rises ``settings.height`` over ``settings.duration`` (the free hand's weld target straight up,
or the arm along its IK path: :mod:`graspbo.engines.mujoco.mounts`) while the fingers keep
their closure command, then holds for ``settings.hold_time``.
"""

from __future__ import annotations

from collections.abc import Callable

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.outcome import LiftResult
from graspbo.sim.lift import LiftSettings
from graspbo.sim.lift_test import raise_and_hold


def lift_and_hold(scene: MujocoScene, move: Callable[[float], None], settings: LiftSettings,
                  lost_distance: float) -> LiftResult:
    """Raise the closed hand with ``move`` (to a fraction of ``settings.height``), hold, and
    judge.

    Raises
    ------
    PhysicsFault
        The state became non-finite or the object was lost.
    """
    return raise_and_hold(scene, move, settings, lost_distance,
                          touches_table=scene.object_touches_table,
                          touches_hand=scene.object_touches_hand)


__all__ = ["lift_and_hold"]
