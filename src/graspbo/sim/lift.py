"""The lift test: raise the closed hand, hold, and judge whether the object came along.

How the palm is raised belongs to the mount (a free hand's constraint moves straight up; an
arm follows an IK path); the raising, holding and the verdict are the same for both, and for
every engine (:mod:`graspbo.sim.lift_test`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from graspbo.outcome import LiftResult
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.lift_test import raise_and_hold
from graspbo.sim.scene import Scene

#: Moves the palm to the given fraction (0 to 1) of the lift height.
LiftDrive = Callable[[float], None]


@dataclass(frozen=True)
class LiftSettings:
    """The lift test.

    Parameters
    ----------
    height : float
        How far the palm is raised, metres, default 0.10.
    duration : float
        Time taken to raise it, seconds, default 1.0.
    hold_time : float
        Time the object must then stay in the hand, seconds, default 5.0.
    min_rise_fraction : float
        The object's centre of mass must end at least this fraction of ``height`` higher
        than before, default 0.5.
    """

    height: float = 0.10
    duration: float = 1.0
    hold_time: float = 5.0
    min_rise_fraction: float = 0.5

    def __post_init__(self) -> None:
        if not (self.height > 0.0 and self.duration > 0.0 and self.hold_time >= 0.0):
            raise ValueError("LiftSettings needs height > 0, duration > 0 and hold_time >= 0")
        if not 0.0 < self.min_rise_fraction <= 1.0:
            raise ValueError("LiftSettings.min_rise_fraction must be in (0, 1]")


def failed_lift(reason: str) -> LiftResult:
    """The result of a lift that could not start."""
    return LiftResult(success=False, rise=0.0, slip=0.0, reason=reason)


def lift_and_hold(scene: Scene, drive: LiftDrive, law: ClosingLaw, t: float,
                  settings: LiftSettings, lost_distance: float) -> LiftResult:
    """Raise the palm with ``drive`` while the fingers keep closing, hold, and judge
    (:func:`graspbo.sim.lift_test.raise_and_hold`).

    Parameters
    ----------
    scene : Scene
        The scene with the hand closed on the object.
    drive : callable
        Moves the palm to a fraction of the lift height (called before every step).
    law : ClosingLaw
        The closing law, continued from time ``t``.
    settings : LiftSettings
        Height, duration, hold time and the rise the verdict needs.
    lost_distance : float
        An object farther than this from its rest position is lost, metres.

    Raises
    ------
    PhysicsFault
        The state became non-finite or the object was lost.
    """
    dt = scene.physics.time_step

    def move(fraction: float) -> None:
        nonlocal t
        drive(fraction)
        law.apply(scene.hand, t)
        t += dt

    return raise_and_hold(scene, move, settings, lost_distance,
                          touches_table=scene.object_touches_table,
                          touches_hand=scene.object_touches_hand)


__all__ = ["LiftDrive", "LiftSettings", "failed_lift", "lift_and_hold"]
