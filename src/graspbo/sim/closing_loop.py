"""The closing of the placed hand until its joints settle, written once for every engine.

An engine supplies how the closing law is commanded at a time after the closing started, how
its finger joints move and how fast the object goes; the loop, the settle criterion of
:class:`graspbo.sim.closing.ClosingSettings` and the runaway verdict at the cap are these.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from graspbo.sim.engine_scene import EngineScene
from graspbo.sim.physics_fault import PhysicsFault

if TYPE_CHECKING:
    from graspbo.sim.closing import ClosingSettings


def close_until_settled(scene: EngineScene, closing_duration: float,
                        settings: ClosingSettings, command: Callable[[float], object],
                        joint_velocities: Callable[[], np.ndarray],
                        object_speed: Callable[[], float]) -> float:
    """Step the closing until the joints settle or the cap; the simulated closing time.

    Parameters
    ----------
    scene : EngineScene
        The scene with the open hand placed.
    closing_duration : float
        Seconds the closing law's reference travels (no settling counts before it ends).
    settings : ClosingSettings
        Settle velocity and window, the cap, the runaway speed and the lost distance.
    command : callable
        Commands the closing law for a time after the closing started (before each step).
    joint_velocities : callable
        The finger joint velocities now, rad/s.
    object_speed : callable
        The object's linear speed now, m/s.

    Raises
    ------
    PhysicsFault
        The state became non-finite, the object was lost, or it still ran away at the cap.
    """
    dt = scene.physics.time_step
    quiet_needed = scene.physics.steps(settings.settle_window)
    quiet = 0
    max_steps = scene.physics.steps(max(settings.max_time, closing_duration))
    for step in range(max_steps):
        t = step * dt
        command(t)
        scene.step()
        if step % 10 == 0:
            scene.check_physics(scene.object_position(), settings.lost_distance)
        if t < closing_duration:
            continue
        still = np.abs(joint_velocities()).max() < settings.settle_velocity
        quiet = quiet + 1 if still else 0
        if quiet >= quiet_needed:
            return (step + 1) * dt
    if object_speed() > settings.runaway_speed:
        raise PhysicsFault("step_budget")
    return max_steps * dt


__all__ = ["close_until_settled"]
