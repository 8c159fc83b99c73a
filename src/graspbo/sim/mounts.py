"""How the hand is carried: free-floating, or on the arm beside the workbench.

A mount places the open hand at a pose in a :class:`~graspbo.sim.scene.Scene` (or says why the
pose is infeasible), holds it there while the fingers close, raises it for the lift test and
carries it along a path of palm frames for the transport test.
:class:`FreeMount` teleports the palm and holds it with a constraint; :class:`ArmMount` runs
the feasibility gate (capability map, IK, workbench and self collisions, the approach) and
holds the palm where the arm's forward kinematics puts it, the arm's links being part of the
physics world.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from graspbo.outcome import GraspPose
from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilityResult, FeasibilitySettings
from graspbo.sim.arm.robot import Arm, ArmSpec
from graspbo.sim.bullet import CONTACT_DISTANCE, CONTACT_LINK_A
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.lift import LiftDrive
from graspbo.sim.scene import Scene
from graspbo.transforms import matrix_to_quaternion, pose_transform

#: Force limit of each arm joint's position servo, N·m (the iiwa URDF's effort limit).
ARM_JOINT_FORCE = 300.0
#: Number of IK waypoints of the arm's lift path.
LIFT_WAYPOINTS = 5
#: Gate verdicts an arm mount remembers (the poses checked since the last executions).
GATE_MEMORY = 256
#: Index of the link name in a ``getJointInfo`` row.
JOINT_LINK_NAME = 12


@dataclass(frozen=True, eq=False)
class Placement:
    """Where a mount put the open hand for a pose.

    ``infeasible_reason`` is set when the pose failed the mount's feasibility check (the hand
    was not placed); ``colliding_links`` are the hand links penetrating the object at the pose
    (or on the arm's approach); ``arm_q`` is the arm's grasp configuration.
    """

    infeasible_reason: str | None = None
    colliding_links: tuple[str, ...] = ()
    arm_q: np.ndarray | None = None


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

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive | str:
        """The palm motion raising the grasp by ``height``, or why it cannot be raised."""
        ...

    def path_drive(self, scene: Scene, frames: np.ndarray) -> LiftDrive | str:
        """The palm motion along ``frames`` (world palm poses (n, 4, 4), the first where the
        palm is now), or why it cannot follow them."""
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

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive:
        """Move the holding constraint straight up."""

        def drive(fraction: float) -> None:
            target = pose.position + np.array([0.0, 0.0, height * fraction])
            scene.move_palm(target, pose.orientation)

        return drive

    def path_drive(self, scene: Scene, frames: np.ndarray) -> LiftDrive:
        """Move the holding constraint along the frames: positions interpolated linearly,
        orientations by normalized quaternion interpolation (within 0.05 degrees of the
        constant-speed rotation for frames up to 10 degrees apart)."""
        positions = frames[:, :3, 3]
        quaternions = np.array([matrix_to_quaternion(frame[:3, :3]) for frame in frames])
        segments = len(frames) - 1

        def drive(fraction: float) -> None:
            s = min(1.0, max(0.0, fraction)) * segments
            index = min(int(s), segments - 1)
            weight = s - index
            first, second = quaternions[index], quaternions[index + 1]
            second = second if float(first @ second) >= 0.0 else -second
            blend = (1.0 - weight) * first + weight * second
            scene.move_palm(positions[index] + weight * (positions[index + 1] - positions[index]),
                            blend / np.linalg.norm(blend))

        return drive


def pose_frame(pose: GraspPose) -> np.ndarray:
    """World palm pose (4, 4) of a :class:`GraspPose`."""
    return pose_transform(pose.position, pose.orientation)


class ArmMount:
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
        self.arm_spec = arm or ArmSpec()
        self._capability = capability
        self.feasibility = feasibility or FeasibilitySettings()
        # The gate's verdicts of recent poses: a pose is checked before it is executed, and the
        # gate's IK search is the expensive part of both.
        self._verdicts: dict[bytes, FeasibilityResult] = {}

    def attach(self, scene: Scene) -> None:
        """Load the arm beside the table, bolt the hand to its flange, set up the gate."""
        palm_thickness = scene.hand_spec.palm_size[2]
        if isinstance(self._capability, CapabilityMap):
            self.capability_map = self._capability
        else:
            self.capability_map = capability_map_for(self.arm_spec, scene.table_spec,
                                                     palm_thickness, self._capability)
        self.arm = Arm(scene.client, self.arm_spec, scene.table_spec, palm_thickness)
        # The palm is bolted to the flange: their faces touch by construction.
        p.setCollisionFilterPair(self.arm.body, scene.hand.body, self.arm.flange_link, -1, 0,
                                 physicsClientId=scene.client)
        self.gate = FeasibilityGate(self.arm, self.capability_map, [scene.table],
                                    self.feasibility, hand=scene.hand.body)

    def check(self, scene: Scene, pose: GraspPose, tolerance: float) -> str | None:
        """The gate's reason (map, IK, workbench, self, approach) or an arm or approach
        collision with the object, or ``None``: the verdict of :meth:`place`."""
        return self.place(scene, pose, tolerance).infeasible_reason

    def _hold_arm(self, q: np.ndarray) -> None:
        p.setJointMotorControlArray(
            self.arm.body, self.arm.joints, p.POSITION_CONTROL, targetPositions=q.tolist(),
            forces=[ARM_JOINT_FORCE] * len(self.arm.joints), physicsClientId=self.arm.client,
        )

    def _arm_object_links(self, scene: Scene, tolerance: float) -> list[str]:
        points = p.getClosestPoints(self.arm.body, scene.object, 0.0,
                                    physicsClientId=scene.client)
        links = sorted({row[CONTACT_LINK_A] for row in points
                        if row[CONTACT_DISTANCE] < -tolerance})
        return [p.getJointInfo(self.arm.body, link,
                               physicsClientId=scene.client)[JOINT_LINK_NAME].decode()
                if link >= 0 else "arm_base" for link in links]

    def _approach_collision(self, scene: Scene, path: tuple[np.ndarray, ...],
                            tolerance: float) -> bool:
        """True when a hand or arm link penetrates the object on the way to the pose."""
        for q in path[:-1]:  # the last configuration is the pose itself
            self.arm.set_joints(q)
            self.gate.place_hand()
            if scene.colliding_links(tolerance) or self._arm_object_links(scene, tolerance):
                return True
        return False

    def _gate(self, frame: np.ndarray) -> FeasibilityResult:
        """The gate's verdict of a palm pose, the arm left in the configuration it found
        (the first IK solution of an infeasible pose); recent verdicts are reused."""
        key = frame.tobytes()
        result = self._verdicts.get(key)
        if result is None:
            result = self.gate.check(frame)
            if len(self._verdicts) >= GATE_MEMORY:
                del self._verdicts[next(iter(self._verdicts))]
            self._verdicts[key] = result
        elif result.solution is not None:
            self.arm.set_joints(result.solution.q)
            self.gate.place_hand()
        return result

    def place(self, scene: Scene, pose: GraspPose, tolerance: float) -> Placement:
        """Run the gate; on a feasible pose put the arm in its grasp configuration.

        Only hand links penetrating the object at the pose count as colliding links (``n_j``,
        as the paper counts them); an arm link penetrating the object at the pose
        (``"arm_collision"``), or any link on the approach (``"approach_collision"``), makes
        the pose infeasible.
        """
        scene.restore()
        result = self._gate(pose_frame(pose))
        if not result.feasible or result.solution is None:
            return Placement(infeasible_reason=result.reason)
        q = result.solution.q
        self.arm.set_joints(q)
        self.gate.place_hand()
        colliding = scene.colliding_links(tolerance)
        if self._arm_object_links(scene, tolerance):
            return Placement(infeasible_reason="arm_collision")
        if self._approach_collision(scene, result.path, tolerance):
            return Placement(infeasible_reason="approach_collision")
        self.arm.set_joints(q)
        palm = self.arm.palm_frame()
        position, orientation = palm[:3, 3], matrix_to_quaternion(palm[:3, :3])
        scene.hand.reset_palm(position, orientation)
        scene.hand.reset_joints(scene.hand_spec.preshape_angles)
        scene.hold_palm(position, orientation)
        self._hold_arm(q)
        return Placement(colliding_links=colliding, arm_q=q)

    def _ik_path(self, start: np.ndarray, frames: np.ndarray) -> list[np.ndarray] | None:
        """Arm configurations from ``start`` through the palm ``frames`` (each IK seeded by the
        one before), or ``None`` when a frame has no solution or the arm would jump."""
        path = [start]
        for waypoint in frames:
            solution = self.arm.solve_ik(waypoint, first_seeds=path[-1])
            if solution is None or np.max(np.abs(solution.q - path[-1])) > (
                    self.feasibility.max_joint_step):
                return None
            path.append(solution.q)
        return path

    def _plan(self, scene: Scene, start: np.ndarray,
              frames: np.ndarray) -> list[np.ndarray] | None:
        """:meth:`_ik_path` on a scratch copy of the arm state (IK moves the joints: they are
        saved and restored)."""
        current = self.arm.joint_angles()
        velocities = [state[1] for state in p.getJointStates(self.arm.body, self.arm.joints,
                                                               physicsClientId=scene.client)]
        path = self._ik_path(start, frames)
        for joint, angle, velocity in zip(self.arm.joints, current, velocities, strict=True):
            p.resetJointState(self.arm.body, joint, float(angle), velocity,
                              physicsClientId=scene.client)
        return path

    def lift_drive(self, scene: Scene, pose: GraspPose, placement: Placement,
                   height: float) -> LiftDrive | str:
        """Follow an IK path that raises the palm; the hand follows the flange."""
        assert placement.arm_q is not None
        frame = pose_frame(pose)
        waypoints = np.repeat(frame[None], LIFT_WAYPOINTS, axis=0)
        waypoints[:, 2, 3] += height * np.arange(1, LIFT_WAYPOINTS + 1) / LIFT_WAYPOINTS
        path = self._plan(scene, placement.arm_q, waypoints)
        if path is None:
            return "arm_cannot_lift"
        return self._joint_drive(scene, path)

    def path_drive(self, scene: Scene, frames: np.ndarray) -> LiftDrive | str:
        """Follow IK configurations through the frames from the arm's configuration now;
        ``"transport_unreachable"`` when the arm cannot follow them."""
        path = self._plan(scene, self.arm.joint_angles(), frames[1:])
        if path is None:
            return "transport_unreachable"
        return self._joint_drive(scene, path)

    def _joint_drive(self, scene: Scene, path: list[np.ndarray]) -> LiftDrive:
        """Servo the arm along ``path`` (joints interpolated linearly between its
        configurations); the hand follows the flange."""
        segments = len(path) - 1

        def drive(fraction: float) -> None:
            s = fraction * segments
            index = min(int(s), segments - 1)
            self._hold_arm(path[index] + (s - index) * (path[index + 1] - path[index]))
            palm = self.arm.palm_frame()
            scene.move_palm(palm[:3, 3], matrix_to_quaternion(palm[:3, :3]))

        return drive


__all__ = ["ArmMount", "FreeMount", "Mount", "Placement", "pose_frame"]
