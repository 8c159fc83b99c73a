"""How the hand is carried in MuJoCo: free-floating at its mocap weld, or on the arm.

Each mount places the open hand at a pose (or says why the pose is infeasible, with the
PyBullet mounts' reasons, :mod:`graspbo.sim.mounts`; the arm's gate, verdicts and IK paths
are :class:`graspbo.sim.arm_mount.GatedArmMount`'s) and gives the palm motions of the lift
test and of the transport test's carry. :class:`MujocoFreeMount` teleports the palm and moves
its weld's target; :class:`MujocoArmMount` runs the gate
(:class:`~graspbo.engines.mujoco.arm_gate.MujocoGate`), puts the arm in the grasp
configuration, and lifts and carries along IK paths with the arm's servos.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import mujoco
import numpy as np

from graspbo.engines.mujoco.arm import MujocoArm
from graspbo.engines.mujoco.arm_gate import MujocoGate
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.outcome import GraspPose
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilitySettings
from graspbo.sim.arm.robot import Arm
from graspbo.sim.arm_mount import (
    GatedArmMount,
    Placement,
    ik_path,
    joint_motion,
    resolve_capability,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.transport import frame_motion

#: Moves the palm to a fraction (0 to 1) of the lift height.
LiftMove = Callable[[float], None]


class MujocoMount(Protocol):
    """What carries the hand in a MuJoCo scene."""

    def check(self, pose: GraspPose, tolerance: float) -> str | None:
        """The reason ``pose`` is infeasible, or ``None`` (the verdict of :meth:`place`)."""
        ...

    def place(self, pose: GraspPose, tolerance: float) -> Placement:
        """Restore the scene and put the open hand at ``pose``, ready to close."""
        ...

    def start_collisions(self, pose: GraspPose, tolerance: float) -> tuple[str, ...]:
        """The hand links the open hand at ``pose`` penetrates the object with (by more than
        ``tolerance``): the ``n_j`` an execution would start with. No closing, no stepping."""
        ...

    def lift_move(self, pose: GraspPose, placement: Placement,
                  height: float) -> LiftMove | str:
        """The palm motion raising the grasp by ``height``, or why it cannot be raised."""
        ...

    def path_drive(self, frames: np.ndarray) -> tuple[LiftMove, int] | str:
        """The palm motion along a carry's ``frames`` (:mod:`graspbo.sim.transport`) and
        which of its candidates it follows, or why none can be followed."""
        ...

    def close(self) -> None:
        """Release what the mount holds (idempotent)."""
        ...


class MujocoFreeMount:
    """The free-floating hand, its palm welded to a mocap target."""

    def __init__(self, scene: MujocoScene) -> None:
        self.scene = scene

    def check(self, pose: GraspPose, tolerance: float) -> str | None:
        """``"workbench_collision"`` when the open hand at ``pose`` penetrates the table."""
        self.scene.place_palm(pose.position, pose.orientation)
        return "workbench_collision" if self.scene.hand_touches_table() else None

    def place(self, pose: GraspPose, tolerance: float) -> Placement:
        """Teleport the open hand to ``pose``; infeasible when it penetrates the table."""
        reason = self.check(pose, tolerance)
        if reason is not None:
            return Placement(infeasible_reason=reason)
        return Placement(colliding_links=self.scene.colliding_links(tolerance))

    def start_collisions(self, pose: GraspPose, tolerance: float) -> tuple[str, ...]:
        """The hand links penetrating the object with the open hand put at ``pose``."""
        self.scene.place_palm(pose.position, pose.orientation)
        return self.scene.colliding_links(tolerance)

    def lift_move(self, pose: GraspPose, placement: Placement, height: float) -> LiftMove:
        """Move the weld's target straight up."""

        def move(fraction: float) -> None:
            self.scene.move_palm(pose.position + np.array([0.0, 0.0, height * fraction]),
                                 pose.orientation)

        return move

    def path_drive(self, frames: np.ndarray) -> tuple[LiftMove, int]:
        """Move the weld's target along the frames (the stated path, candidate 0;
        :func:`~graspbo.sim.transport.frame_motion`)."""
        motion = frame_motion(frames)

        def move(fraction: float) -> None:
            self.scene.move_palm(*motion(fraction))

        return move, 0

    def close(self) -> None:
        """Nothing to release."""


class MujocoArmMount(GatedArmMount[MujocoScene]):
    """The hand on the arm of a MuJoCo scene built with an arm.

    Parameters
    ----------
    scene : MujocoScene
        The scene, with its arm (``scene.arm_spec``).
    capability : CapabilitySpec or CapabilityMap or None
        The capability map, or the spec of the one to load from the cache (or build); the
        PyBullet arm mount's default.
    feasibility : FeasibilitySettings or None
        The gate's settings (default :class:`FeasibilitySettings` ()).
    """

    def __init__(self, scene: MujocoScene,
                 capability: CapabilitySpec | CapabilityMap | None = None,
                 feasibility: FeasibilitySettings | None = None) -> None:
        if scene.arm_spec is None:
            raise ValueError("the scene has no arm")
        super().__init__(feasibility)
        self.scene = scene
        palm = scene.hand_spec.palm_size[2]
        self.capability_map = resolve_capability(capability, scene.arm_spec, scene.table_spec,
                                                 palm)
        self.arm = MujocoArm(scene)
        self._client = p.connect(p.DIRECT)
        self.ik = Arm(self._client, scene.arm_spec, scene.table_spec, palm)
        self.gate = MujocoGate(self.ik, self.capability_map, self.arm, self.feasibility)
        scene.restore()

    def check(self, pose: GraspPose, tolerance: float) -> str | None:
        """The gate's reason, or an arm or approach collision with the object, or ``None``."""
        return self.place(pose, tolerance).infeasible_reason

    def _pose_arm(self, q: np.ndarray) -> None:
        """Teleport the scene's arm to ``q``, the palm on its flange."""
        self.arm.set_configuration(q)

    def _arm_in_object(self, scene: MujocoScene, tolerance: float) -> bool:
        """True when an arm link penetrates the object by more than ``tolerance``."""
        return bool(self.arm.object_links(tolerance))

    def _ready(self, scene: MujocoScene, q: np.ndarray) -> None:
        """The arm at ``q`` servoed there, the open hand on its flange."""
        self.arm.set_configuration(q)
        scene.reset_joints(scene.hand_spec.preshape_angles)
        self.arm.hold(q)
        mujoco.mj_forward(scene.model, scene.data)

    def place(self, pose: GraspPose, tolerance: float) -> Placement:
        """Run the gate; on a feasible pose put the arm in its grasp configuration, servoed
        there, the open hand on its flange (the PyBullet arm mount's verdicts,
        :meth:`GatedArmMount._gated_placement`)."""
        return self._gated_placement(self.scene, pose, tolerance)

    def start_collisions(self, pose: GraspPose, tolerance: float) -> tuple[str, ...]:
        """The hand links penetrating the object with the arm at the gate's configuration of
        ``pose`` (:meth:`GatedArmMount._start_collisions`)."""
        return self._start_collisions(self.scene, pose, tolerance)

    def _plan(self, start: np.ndarray, frames: np.ndarray) -> list[np.ndarray] | None:
        """:func:`ik_path` with the kinematic client's arm (the scene's arm is not moved)."""
        return ik_path(self.ik, start, frames, self.feasibility.max_joint_step)

    def _arm_angles(self) -> np.ndarray:
        """The scene's arm joint angles now."""
        return self.arm.joint_angles()

    def lift_move(self, pose: GraspPose, placement: Placement,
                  height: float) -> LiftMove | str:
        """Servo the arm along an IK path that raises the palm; the hand follows on its
        weld."""
        motion = self._lift_motion(pose, placement, height)
        if isinstance(motion, str):
            return motion

        def move(fraction: float) -> None:
            self.arm.hold(motion(fraction))

        return move

    def path_drive(self, frames: np.ndarray) -> tuple[LiftMove, int] | str:
        """Servo the arm through the first carry of :meth:`carry_plan` (the stated path when
        the arm can follow it), with its index; ``"transport_unreachable"`` when it can
        follow none."""
        plan = self.carry_plan(frames)
        if plan is None:
            return "transport_unreachable"
        index, path = plan
        motion = joint_motion(path)

        def move(fraction: float) -> None:
            self.arm.hold(motion(fraction))

        return move, index

    def close(self) -> None:
        """Disconnect the kinematic client of the IK (idempotent)."""
        if self._client >= 0 and p.isConnected(self._client):
            p.disconnect(self._client)
        self._client = -1


__all__ = ["LiftMove", "MujocoArmMount", "MujocoFreeMount", "MujocoMount"]
