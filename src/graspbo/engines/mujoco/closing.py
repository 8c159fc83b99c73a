"""The closing of the hand in MuJoCo: the closing law's gains on the actuators and its command.

The law is :class:`graspbo.sim.closing.ClosingLaw` (per-joint stiffness, damping and torque
limit; the reference travelling from the preshape to the target at the spec's closing speed).
Here it is carried by the model's actuators (:func:`graspbo.engines.mujoco.mjcf.closure_gains`)
and driven by one closure command ``s(t)`` shared by every joint, so MuJoCo integrates the
damping implicitly. :func:`close_hand` runs it until the joints settle, with the settings and
the settle criterion of the PyBullet closing (:class:`graspbo.sim.closing.ClosingSettings`).
"""

from __future__ import annotations

import numpy as np

from graspbo.engines.mujoco.mjcf import closure_gains
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.sim.closing import ClosingLaw, ClosingSettings
from graspbo.sim.closing_loop import close_until_settled


def set_law(scene: MujocoScene, law: ClosingLaw) -> None:
    """Put ``law``'s gains (its stiffness) on the scene's finger actuators."""
    gain, bias, limit = closure_gains(law)
    model = scene.model
    hand = scene.hand_actuators
    model.actuator_gainprm[hand, :1] = gain
    model.actuator_biasprm[hand, :3] = bias
    model.actuator_forcerange[hand] = np.column_stack([-limit, limit])


def command(scene: MujocoScene, law: ClosingLaw, t: float) -> None:
    """Set the closure command for time ``t`` after the closing started, and the hand's
    contacts with the object for that time (:meth:`MujocoScene.ease_hand_contacts`)."""
    duration = law.closing_duration
    s = 1.0 if duration <= 0.0 else min(max(t / duration, 0.0), 1.0)
    scene.data.ctrl[scene.hand_actuators] = s
    scene.ease_hand_contacts(t)


def close_hand(scene: MujocoScene, law: ClosingLaw, settings: ClosingSettings) -> float:
    """Close the placed hand until its joints settle or the cap; the simulated closing time
    (:func:`graspbo.sim.closing_loop.close_until_settled`).

    Raises
    ------
    PhysicsFault
        The state became non-finite, the object was lost, or it still ran away at the cap.
    """
    set_law(scene, law)
    return close_until_settled(scene, law.closing_duration, settings,
                               lambda t: command(scene, law, t), scene.joint_velocities,
                               scene.object_speed)


__all__ = ["close_hand", "command", "set_law"]
