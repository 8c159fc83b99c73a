"""How the hand is carried: free-floating, or on the arm beside the workbench.

A mount places the open hand at a pose in a :class:`~graspbo.sim.scene.Scene` (or says why the
pose is infeasible), holds it there while the fingers close, raises it for the lift test and
carries it along a path of palm frames for the transport test.
:class:`FreeMount` teleports the palm and holds it with a constraint; :class:`ArmMount` runs
the feasibility gate (capability map, IK, workbench and self collisions, the approach) and
holds the palm where the arm's forward kinematics puts it, the arm's links being part of the
physics world (the gate's verdicts, the placement's collision verdicts and the IK lift path are
:class:`~graspbo.sim.arm_mount.GatedArmMount`'s, shared with MuJoCo's arm mount).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from graspbo.outcome import GraspPose
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilitySettings
from graspbo.sim.arm.robot import Arm, ArmSpec
from graspbo.sim.arm_mount import (
    GatedArmMount,
    JointMotion,
    Placement,
    ik_path,
    joint_motion,
    pose_frame,
    resolve_capability,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.lift import LiftDrive
from graspbo.sim.scene import Scene
from graspbo.sim.transport import frame_motion
from graspbo.transforms import matrix_to_quaternion

#: Force limit of each arm joint's position servo, N·m (the iiwa URDF's effort limit).
ARM_JOINT_FORCE = 300.0


class Mount(Protocol):
    """What carries the hand: placement, feasibility and the lift motion."""

    def attach(self, scene: Scene) -> None:
        """Add the mount's bodies to a freshly built scene (before its state is saved)."""
        ...

    def check(self, scene: Scene, pose: GraspPose, tolerance: float) -> str | None:
        """The reason ``pose`` is infeasible, or ``None``: no closing, no stepping (exactly the
        verdict :meth:`place` would give)."""
        ...

    def place(self, scene: Scene, pose: GraspPose, tolerance: float) -> Placement:
        """Restore the scene and put the open hand at ``pose``, ready to close."""
        ...

    def start_collisions(self, scene: Scene, pose: GraspPose,
                         tolerance: float) -> tuple[str, ...]:
        """The hand links the open hand at ``pose`` penetrates the object with (by more than
        ``tolerance``): the ``n_j`` an execution would start with. No closing, no stepping."""
        ...

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive | str:
        """The palm motion raising the grasp by ``height``, or why it cannot be raised."""
        ...

    def path_drive(self, scene: Scene, frames: np.ndarray) -> tuple[LiftDrive, int] | str:
        """The palm motion along ``frames`` (world palm poses (n, 4, 4), the first where the
        palm is now: the transport test's stated path) and which of
        :func:`~graspbo.sim.transport.carry_candidates` it follows (0: ``frames``; an arm
        follows the first it can), or why it cannot follow any."""
        ...


class FreeMount:
    """A free-floating hand, held at the pose by a force-limited constraint."""

    def attach(self, scene: Scene) -> None:
        """Nothing to add: the scene's hand is already free-floating."""

    def _place_palm(self, scene: Scene, pose: GraspPose) -> None:
        scene.restore()
        scene.hand.reset_palm(pose.position, pose.orientation)
        scene.hold_palm(pose.position, pose.orientation)
        scene.detect_collisions()

    def check(self, scene: Scene, pose: GraspPose, tolerance: float) -> str | None:
        """``"workbench_collision"`` when the open hand touches the table at the pose."""
        self._place_palm(scene, pose)
        return "workbench_collision" if scene.hand_touches_table() else None

    def place(self, scene: Scene, pose: GraspPose, tolerance: float) -> Placement:
        """Teleport the open hand to ``pose``; infeasible when it touches the table."""
        self._place_palm(scene, pose)
        if scene.hand_touches_table():
            return Placement(infeasible_reason="workbench_collision")
        return Placement(colliding_links=scene.colliding_links(tolerance))

    def start_collisions(self, scene: Scene, pose: GraspPose,
                         tolerance: float) -> tuple[str, ...]:
        """The hand links penetrating the object with the open hand teleported to ``pose``."""
        self._place_palm(scene, pose)
        return scene.colliding_links(tolerance)

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive:
        """Move the holding constraint straight up."""

        def drive(fraction: float) -> None:
            target = pose.position + np.array([0.0, 0.0, height * fraction])
            scene.move_palm(target, pose.orientation)

        return drive

    def path_drive(self, scene: Scene, frames: np.ndarray) -> tuple[LiftDrive, int]:
        """Move the holding constraint along the frames (the stated path, candidate 0;
        :func:`~graspbo.sim.transport.frame_motion`)."""
        motion = frame_motion(frames)

        def drive(fraction: float) -> None:
            scene.move_palm(*motion(fraction))

        return drive, 0


class ArmMount(GatedArmMount[Scene]):
    """The hand bolted to the flange of the arm beside the workbench.

    Parameters
    ----------
    arm : ArmSpec
        The arm, its mount beside the table and its IK settings (default :class:`ArmSpec` ()).
    capability : CapabilitySpec or CapabilityMap or None
        The capability map to use, or the spec of the one to load from the cache (or build);
        default ``CapabilitySpec()``.
    feasibility : FeasibilitySettings
        Map threshold, stand-off and approach steps (default :class:`FeasibilitySettings` ()).
    """

    def __init__(self, arm: ArmSpec | None = None,
                 capability: CapabilitySpec | CapabilityMap | None = None,
                 feasibility: FeasibilitySettings | None = None) -> None:
        super().__init__(feasibility)
        self.arm_spec = arm or ArmSpec()
        self._capability = capability

    def attach(self, scene: Scene) -> None:
        """Load the arm beside the table, bolt the hand to its flange, set up the gate."""
        palm_thickness = scene.hand_spec.palm_size[2]
        self.capability_map = resolve_capability(self._capability, self.arm_spec,
                                                 scene.table_spec, palm_thickness)
        self.arm = Arm(scene.client, self.arm_spec, scene.table_spec, palm_thickness)
        # The palm is bolted to the flange: their faces touch by construction.
        scene.ignore_collision(self.arm.body, self.arm.flange_link, -1)
        self.gate = FeasibilityGate(self.arm, self.capability_map, [scene.table],
                                    self.feasibility, hand=scene.hand.body,
                                    palm_offset=scene.hand.palm_offset)

    def check(self, scene: Scene, pose: GraspPose, tolerance: float) -> str | None:
        """The gate's reason (map, IK, workbench, self, approach) or an arm or approach
        collision with the object, or ``None``: the verdict of :meth:`place`."""
        return self.place(scene, pose, tolerance).infeasible_reason

    def _hold_arm(self, q: np.ndarray) -> None:
        p.setJointMotorControlArray(
            self.arm.body, self.arm.joints, p.POSITION_CONTROL, targetPositions=q.tolist(),
            forces=[ARM_JOINT_FORCE] * len(self.arm.joints), physicsClientId=self.arm.client,
        )

    def _pose_arm(self, q: np.ndarray) -> None:
        """Teleport the arm to ``q`` and the hand to its flange."""
        self.arm.set_joints(q)
        self.gate.place_hand()

    def _arm_in_object(self, scene: Scene, tolerance: float) -> bool:
        """True when an arm link penetrates the object by more than ``tolerance``."""
        return bool(scene.links_penetrating_object(self.arm.body, tolerance))

    def _ready(self, scene: Scene, q: np.ndarray) -> None:
        """The arm at ``q`` servoed there, the open hand held at the flange's palm frame."""
        self.arm.set_joints(q)
        palm = self.arm.palm_frame()
        position, orientation = palm[:3, 3], matrix_to_quaternion(palm[:3, :3])
        scene.hand.reset_palm(position, orientation)
        scene.hand.reset_joints(scene.hand_spec.preshape_angles)
        scene.hold_palm(position, orientation)
        self._hold_arm(q)

    def place(self, scene: Scene, pose: GraspPose, tolerance: float) -> Placement:
        """Run the gate; on a feasible pose put the arm in its grasp configuration, servoed
        there, the open hand held on its flange (:meth:`GatedArmMount._gated_placement`)."""
        return self._gated_placement(scene, pose, tolerance)

    def start_collisions(self, scene: Scene, pose: GraspPose,
                         tolerance: float) -> tuple[str, ...]:
        """The hand links penetrating the object with the arm at the gate's configuration of
        ``pose`` (:meth:`GatedArmMount._start_collisions`)."""
        return self._start_collisions(scene, pose, tolerance)

    def _arm_angles(self) -> np.ndarray:
        """The arm's joint angles now."""
        return self.arm.joint_angles()

    def _plan(self, start: np.ndarray, frames: np.ndarray) -> list[np.ndarray] | None:
        """:func:`ik_path` on a scratch copy of the arm state (IK moves the joints: they are
        saved and restored)."""
        arm = self.arm
        current = arm.joint_angles()
        velocities = [state[1] for state in p.getJointStates(arm.body, arm.joints,
                                                               physicsClientId=arm.client)]
        path = ik_path(arm, start, frames, self.feasibility.max_joint_step)
        for joint, angle, velocity in zip(arm.joints, current, velocities, strict=True):
            p.resetJointState(arm.body, joint, float(angle), velocity, physicsClientId=arm.client)
        return path

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive | str:
        """Follow an IK path that raises the palm; the hand follows the flange."""
        motion = self._lift_motion(pose, placement, height)
        if isinstance(motion, str):
            return motion
        return self._joint_drive(scene, motion)

    def path_drive(self, scene: Scene, frames: np.ndarray) -> tuple[LiftDrive, int] | str:
        """Follow IK configurations through the first carry of :meth:`carry_plan` (the
        stated path when the arm can follow it), with its index; ``"transport_unreachable"``
        when the arm can follow none."""
        plan = self.carry_plan(frames)
        if plan is None:
            return "transport_unreachable"
        index, path = plan
        return self._joint_drive(scene, joint_motion(path)), index

    def _joint_drive(self, scene: Scene, motion: JointMotion) -> LiftDrive:
        """Servo the arm along ``motion``; the hand follows the flange."""

        def drive(fraction: float) -> None:
            self._hold_arm(motion(fraction))
            palm = self.arm.palm_frame()
            scene.move_palm(palm[:3, 3], matrix_to_quaternion(palm[:3, :3]))

        return drive


__all__ = ["ArmMount", "FreeMount", "Mount", "Placement", "pose_frame"]
