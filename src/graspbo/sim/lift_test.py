"""The lift test written once for every engine: raise the palm, hold, and judge.

An engine supplies the motion (the palm moved to a fraction of the lift height, with the
fingers kept under their closing law) and its two contact queries; the raising, the holding
and the verdict (:func:`lift_verdict`, a pure function) are these.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from graspbo.outcome import LiftResult
from graspbo.sim.engine_scene import EngineScene

if TYPE_CHECKING:
    from graspbo.sim.lift import LiftSettings


def lift_verdict(rise: float, slip: float, *, touches_table: bool, touches_hand: bool,
                 settings: LiftSettings) -> LiftResult:
    """The lift test's result from what the end of the hold shows.

    Parameters
    ----------
    rise : float
        How much the object's centre of mass rose, metres.
    slip : float
        How far the object moved in the palm's frame, metres.
    touches_table, touches_hand : bool
        Whether the object still presses on the table, and on the hand.
    settings : LiftSettings
        The lift height and the fraction of it the object must rise.

    Returns
    -------
    LiftResult
        Failed as ``"touched_table"`` when the object still presses on the table,
        ``"dropped"`` when it no longer presses on the hand or rose less than
        ``min_rise_fraction`` of the height; a success otherwise.
    """
    if touches_table:
        reason: str | None = "touched_table"
    elif not touches_hand or rise < settings.min_rise_fraction * settings.height:
        reason = "dropped"
    else:
        reason = None
    return LiftResult(success=reason is None, rise=rise, slip=slip, reason=reason)


def raise_and_hold(scene: EngineScene, move: Callable[[float], None], settings: LiftSettings,
                   lost_distance: float, touches_table: Callable[[], bool],
                   touches_hand: Callable[[], bool]) -> LiftResult:
    """Raise the closed hand with ``move``, hold, and judge (:func:`lift_verdict`).

    Parameters
    ----------
    scene : EngineScene
        The scene with the hand closed on the object.
    move : callable
        Moves the palm to a fraction (0 to 1) of the lift height and keeps the fingers
        closing; called before every step.
    settings : LiftSettings
        Height, duration, hold time and the rise the verdict needs.
    lost_distance : float
        An object farther than this from its rest position is lost, metres.
    touches_table, touches_hand : callable
        Whether the object presses on the table, and on the hand, now.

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
        move(min(1.0, (step + 1) / raise_steps))
        scene.step()
        if step % 20 == 0:
            scene.check_physics(scene.object_position(), lost_distance)
    end_world = scene.object_position()
    scene.check_physics(end_world, lost_distance)
    return lift_verdict(
        float(end_world[2] - start_world[2]),
        float(np.linalg.norm(scene.palm_frame_position(end_world) - start_palm)),
        touches_table=touches_table(), touches_hand=touches_hand(), settings=settings)


__all__ = ["lift_verdict", "raise_and_hold"]
