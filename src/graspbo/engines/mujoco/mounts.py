"""How the hand is carried in MuJoCo: free-floating at its mocap weld, or on the arm.

Each mount places the open hand at a pose (or says why the pose is infeasible, with the
PyBullet mounts' reasons, :mod:`graspbo.sim.mounts`) and gives the palm motion of the lift
test. :class:`MujocoFreeMount` teleports the palm and moves its weld's target;
:class:`MujocoArmMount` runs the gate (:class:`~graspbo.engines.mujoco.arm_gate.MujocoGate`),
puts the arm in the grasp configuration and lifts along an IK path with the arm's servos.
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
from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityResult, FeasibilitySettings
from graspbo.sim.arm.robot import Arm
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.mounts import GATE_MEMORY, LIFT_WAYPOINTS, Placement, pose_frame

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

    def lift_move(self, pose: GraspPose, placement: Placement,
                  height: float) -> LiftMove | str:
        """The palm motion raising the grasp by ``height``, or why it cannot be raised."""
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

    def lift_move(self, pose: GraspPose, placement: Placement, height: float) -> LiftMove:
        """Move the weld's target straight up."""

        def move(fraction: float) -> None:
            self.scene.move_palm(pose.position + np.array([0.0, 0.0, height * fraction]),
                                 pose.orientation)

        return move

    def close(self) -> None:
        """Nothing to release."""


class MujocoArmMount:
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
        self.scene = scene
        self.feasibility = feasibility or FeasibilitySettings()
        palm = scene.hand_spec.palm_size[2]
        self.capability_map = (capability if isinstance(capability, CapabilityMap)
                               else capability_map_for(scene.arm_spec, scene.table_spec, palm,
                                                       capability))
        self.arm = MujocoArm(scene)
        self._client = p.connect(p.DIRECT)
        self.ik = Arm(self._client, scene.arm_spec, scene.table_spec, palm)
        self.gate = MujocoGate(self.ik, self.capability_map, self.arm, self.feasibility)
        scene.restore()
        self._verdicts: dict[bytes, FeasibilityResult] = {}

    def check(self, pose: GraspPose, tolerance: float) -> str | None:
        """The gate's reason, or an arm or approach collision with the object, or ``None``."""
        return self.place(pose, tolerance).infeasible_reason

    def _gate(self, frame: np.ndarray) -> FeasibilityResult:
        """The gate's verdict of a palm pose; recent verdicts are reused."""
        key = frame.tobytes()
        result = self._verdicts.get(key)
        if result is None:
            result = self.gate.check(frame)
            if len(self._verdicts) >= GATE_MEMORY:
                del self._verdicts[next(iter(self._verdicts))]
            self._verdicts[key] = result
        return result

    def _approach_collision(self, path: tuple[np.ndarray, ...], tolerance: float) -> bool:
        """True when a hand or arm link penetrates the object on the way to the pose."""
        for q in path[:-1]:  # the last configuration is the pose itself
            self.arm.set_configuration(q)
            if self.scene.colliding_links(tolerance) or self.arm.object_links(tolerance):
                return True
        return False

    def place(self, pose: GraspPose, tolerance: float) -> Placement:
        """Run the gate; on a feasible pose put the arm in its grasp configuration, servoed
        there, the open hand on its flange (the PyBullet arm mount's verdicts: hand links
        penetrating the object count as colliding links, an arm link is
        ``"arm_collision"``, any link on the approach ``"approach_collision"``)."""
        scene = self.scene
        scene.restore()
        result = self._gate(pose_frame(pose))
        if not result.feasible or result.solution is None:
            return Placement(infeasible_reason=result.reason)
        q = result.solution.q
        self.arm.set_configuration(q)
        colliding = scene.colliding_links(tolerance)
        if self.arm.object_links(tolerance):
            return Placement(infeasible_reason="arm_collision")
        if self._approach_collision(result.path, tolerance):
            return Placement(infeasible_reason="approach_collision")
        self.arm.set_configuration(q)
        scene.reset_joints(scene.hand_spec.preshape_angles)
        self.arm.hold(q)
        mujoco.mj_forward(scene.model, scene.data)
        return Placement(colliding_links=colliding, arm_q=q)

    def _ik_path(self, start: np.ndarray, frames: np.ndarray) -> list[np.ndarray] | None:
        """Arm configurations from ``start`` through the palm ``frames`` (each IK seeded by the
        one before), or ``None`` when a frame has no solution or the arm would jump."""
        path = [start]
        for waypoint in frames:
            solution = self.ik.solve_ik(waypoint, first_seeds=path[-1])
            if solution is None or np.max(np.abs(solution.q - path[-1])) > (
                    self.feasibility.max_joint_step):
                return None
            path.append(solution.q)
        return path

    def lift_move(self, pose: GraspPose, placement: Placement,
                  height: float) -> LiftMove | str:
        """Servo the arm along an IK path that raises the palm (joints interpolated linearly
        between its configurations); the hand follows on its weld."""
        assert placement.arm_q is not None
        frame = pose_frame(pose)
        waypoints = np.repeat(frame[None], LIFT_WAYPOINTS, axis=0)
        waypoints[:, 2, 3] += height * np.arange(1, LIFT_WAYPOINTS + 1) / LIFT_WAYPOINTS
        path = self._ik_path(placement.arm_q, waypoints)
        if path is None:
            return "arm_cannot_lift"
        segments = len(path) - 1

        def move(fraction: float) -> None:
            s = fraction * segments
            index = min(int(s), segments - 1)
            self.arm.hold(path[index] + (s - index) * (path[index + 1] - path[index]))

        return move

    def close(self) -> None:
        """Disconnect the kinematic client of the IK (idempotent)."""
        if self._client >= 0 and p.isConnected(self._client):
            p.disconnect(self._client)
        self._client = -1


__all__ = ["LiftMove", "MujocoArmMount", "MujocoFreeMount", "MujocoMount"]
