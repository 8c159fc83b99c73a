"""The lift test in MuJoCo: raise the weld's target straight up, hold, and judge.

The settings and the verdict are those of :mod:`graspbo.sim.lift`: the palm rises
``settings.height`` over ``settings.duration`` while the fingers keep their closure command,
then holds for ``settings.hold_time``; the lift fails as ``"touched_table"`` when the object
still presses on the table, ``"dropped"`` when it no longer presses on the hand or rose less
than ``min_rise_fraction`` of the height; ``slip`` is the object's motion in the palm frame.
"""

from __future__ import annotations

import numpy as np

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.outcome import GraspPose, LiftResult
from graspbo.sim.lift import LiftSettings


def lift_and_hold(scene: MujocoScene, pose: GraspPose, settings: LiftSettings,
                  lost_distance: float) -> LiftResult:
    """Raise the closed hand of ``pose`` by ``settings.height``, hold, and judge.

    Raises
    ------
    PhysicsFault
        The state became non-finite or the object was lost.
    """
    start_world = scene.object_position()
    start_palm = scene.palm_frame_position(start_world)
    raise_steps = scene.physics.steps(settings.duration)
    total = raise_steps + scene.physics.steps(settings.hold_time)
    for step in range(total):
        fraction = min(1.0, (step + 1) / raise_steps)
        scene.move_palm(pose.position + np.array([0.0, 0.0, settings.height * fraction]),
                        pose.orientation)
        scene.step()
        if step % 20 == 0:
            scene.check_physics(scene.object_position(), lost_distance)
    end_world = scene.object_position()
    scene.check_physics(end_world, lost_distance)
    rise = float(end_world[2] - start_world[2])
    slip = float(np.linalg.norm(scene.palm_frame_position(end_world) - start_palm))
    if scene.object_touches_table():
        reason: str | None = "touched_table"
    elif (not scene.object_touches_hand()
          or rise < settings.min_rise_fraction * settings.height):
        reason = "dropped"
    else:
        reason = None
    return LiftResult(success=reason is None, rise=rise, slip=slip, reason=reason)


__all__ = ["lift_and_hold"]
