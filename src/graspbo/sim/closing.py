"""The compliant closing law: a joint-space PD controller under PyBullet's torque control.

Both joints of a finger follow one closure reference that moves from the preshape to the
closing target at :attr:`HandSpec.closing_speed`; each joint is a spring of stiffness k toward
that reference with damping, and its torque is clipped to the finger's torque limit. When an
object stops the proximal phalanx the distal one keeps closing (its spring still pulls), so the
finger wraps around the object as the tendon-coupled CLASH finger does, and the grasp force is
set by k and the torque limit rather than by a position servo's full force.

:func:`close_hand` runs the law in a scene until the joints settle: the one closing path of the
free hand and the arm-mounted hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from graspbo.sim.bullet import pybullet as p
from graspbo.sim.closing_loop import close_until_settled
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand_body import HandBody
from graspbo.sim.scene import Scene


@dataclass(frozen=True)
class ClosingSettings:
    """When a closing counts as settled, and how contacts are read.

    Parameters
    ----------
    settle_velocity : float
        Joints count as still when every |joint velocity| is below this, rad/s, default 0.05
        (loaded joints creep at a few hundredths of a rad/s although the grasp is stable).
    settle_window : float
        How long the joints must stay still, seconds, default 0.05.
    max_time : float
        Cap on the closing phase, seconds of simulated time, default 1.5; a closing that
        reaches it ends normally unless the object is still moving fast.
    runaway_speed : float
        An object faster than this at the cap ends the run with ``"step_budget"``, m/s,
        default 0.1.
    averaging_steps : int
        Steps over which contact forces and taxel readings are averaged, default 10.
    penetration_tolerance : float
        A hand link counts as colliding with the object at the pose when they overlap by
        more than this, metres, default 0.5 mm.
    lost_distance : float
        An object farther than this from where it rested is lost, metres, default 0.5.
    """

    settle_velocity: float = 0.05
    settle_window: float = 0.05
    max_time: float = 1.5
    runaway_speed: float = 0.1
    averaging_steps: int = 10
    penetration_tolerance: float = 5e-4
    lost_distance: float = 0.5

    def __post_init__(self) -> None:
        for name in ("settle_velocity", "settle_window", "max_time", "runaway_speed",
                     "lost_distance"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"ClosingSettings.{name} must be positive")
        if self.averaging_steps < 1:
            raise ValueError("ClosingSettings.averaging_steps must be >= 1")
        if self.penetration_tolerance < 0.0:
            raise ValueError("ClosingSettings.penetration_tolerance must be >= 0")


@dataclass(frozen=True)
class ClosingLaw:
    """Gains and reference of one closing, for a hand spec and a stiffness.

    Parameters
    ----------
    spec : HandModel
        The hand (preshape, target, stiffness, efforts, inertias, damping ratio, closing
        speed): the generated CLASH's :class:`HandSpec` or a described hand.
    stiffness : float or None
        The pose's stiffness (:meth:`HandSpec.joint_stiffness`: a strength-1 CLASH finger's
        k in N·m/rad; a multiplier of a described hand's stiffnesses); ``None``: the hand's.
    """

    spec: HandModel
    stiffness: float | None = None

    def __post_init__(self) -> None:
        if self.stiffness is not None and not (np.isfinite(self.stiffness) and self.stiffness > 0):
            raise ValueError(f"stiffness must be positive, got {self.stiffness}")

    @cached_property
    def k(self) -> np.ndarray:
        """Per-joint stiffness, N·m/rad."""
        return self.spec.joint_stiffness(self.stiffness)

    @cached_property
    def d(self) -> np.ndarray:
        """Per-joint damping, N·m·s/rad: ``damping_ratio`` of critical for each joint."""
        return 2.0 * self.spec.damping_ratio * np.sqrt(self.k * self.spec.joint_inertias())

    @cached_property
    def torque_limit(self) -> np.ndarray:
        """Per-joint effort limit, N·m (N on a prismatic joint)."""
        return self.spec.effort_limits

    @cached_property
    def closing_duration(self) -> float:
        """Seconds for the reference to travel from the preshape to the target."""
        start, target = self._end_points
        travel = np.abs(target - start).max()
        return float(travel / self.spec.closing_speed)

    @cached_property
    def _end_points(self) -> tuple[np.ndarray, np.ndarray]:
        """The preshape and target joint angles, as arrays, shape (n_joints,) each."""
        return (np.asarray(self.spec.preshape_angles, dtype=float),
                np.asarray(self.spec.target_angles, dtype=float))

    def reference(self, t: float) -> np.ndarray:
        """Joint reference at time ``t`` after the closing started, shape (n_joints,)."""
        duration = self.closing_duration
        s = 1.0 if duration <= 0.0 else min(max(t / duration, 0.0), 1.0)
        start, target = self._end_points
        return start + s * (target - start)

    def torques(self, q: np.ndarray, qdot: np.ndarray, t: float) -> np.ndarray:
        """PD torques ``clip(k (q_ref(t) - q) - d qdot, +/- limit)``, shape (n_joints,)."""
        tau = self.k * (self.reference(t) - q) - self.d * qdot
        limit = self.torque_limit
        return np.clip(tau, -limit, limit)

    def apply(self, hand: HandBody, t: float) -> np.ndarray:
        """Read the hand's joints, command the PD torques for the next step, return them.

        The hand's velocity motors must be disabled (:meth:`HandBody.disable_velocity_motors`)
        or they would fight the torques.
        """
        states = p.getJointStates(hand.body, hand.joints, physicsClientId=hand.client)
        q = np.array([state[0] for state in states])
        qdot = np.array([state[1] for state in states])
        tau = self.torques(q, qdot, t)
        p.setJointMotorControlArray(hand.body, hand.joints, p.TORQUE_CONTROL,
                                    forces=tau.tolist(), physicsClientId=hand.client)
        return tau


def close_hand(scene: Scene, law: ClosingLaw, settings: ClosingSettings) -> float:
    """Close the placed hand until its joints settle or the cap; the simulated closing time
    (:func:`graspbo.sim.closing_loop.close_until_settled`).

    Raises
    ------
    PhysicsFault
        The state became non-finite, the object was lost, or it still ran away at the cap.
    """
    return close_until_settled(scene, law.closing_duration, settings,
                               lambda t: law.apply(scene.hand, t),
                               scene.hand.joint_velocities, scene.object_speed)
