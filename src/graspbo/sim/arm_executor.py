"""Grasp execution with the hand on the arm beside the workbench (the paper's full model).

:class:`ArmExecutor` has the interface of the free-hand :class:`GraspExecutor` and reuses its
world, closing law, contact recording and tactile model. Before the hand closes, the pose must
pass the feasibility gate (:mod:`graspbo.sim.arm_feasibility`: capability map, IK, workbench and
self collisions, the pre-grasp approach); an infeasible pose gives ``feasible=False`` with the
reason. Hand links that meet the object on the approach count as colliding links (``n_j``),
like links penetrating it at the pose. The lift test is done by the arm: its joints follow an
IK path that raises the palm, and the hand follows the flange.

While the fingers close, the palm is held where the arm's forward kinematics puts it (the arm
is a stiff position-controlled manipulator at that moment); the arm's links are in the physics
world, so an arm link pushing the object is simulated too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbo.outcome import GraspPose, LiftResult
from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilitySettings
from graspbo.sim.arm.robot import Arm, ArmSpec
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.contacts import ContactAccumulator
from graspbo.sim.executor import GraspExecutor
from graspbo.sim.hand_body import move_palm
from graspbo.sim.objects.catalogue import ObjectModel
from graspbo.sim.world import SavedState
from graspbo.transforms import matrix_to_quaternion, quaternion_to_matrix, transform

#: Force limit of each arm joint's position servo, N·m (the iiwa URDF's effort limit).
ARM_JOINT_FORCE = 300.0
#: Number of IK waypoints of the arm's lift path.
LIFT_WAYPOINTS = 5


def pose_frame(pose: GraspPose) -> np.ndarray:
    """World palm pose (4, 4) of a :class:`GraspPose`."""
    return transform(quaternion_to_matrix(pose.orientation), pose.position)


class ArmExecutor(GraspExecutor):
    """Executes grasps with the hand mounted on the arm, in its own PyBullet client.

    Parameters
    ----------
    obj : ObjectModel or str or Path
        The object, or a catalogue name or file path.
    arm : ArmSpec
        The arm, its mount beside the table and its IK settings (default :class:`ArmSpec` ()).
    capability : CapabilitySpec or CapabilityMap or None
        The capability map to use, or the spec of the one to load from the cache (or build);
        default ``CapabilitySpec()``.
    feasibility : FeasibilitySettings
        Map threshold, stand-off and approach steps (default :class:`FeasibilitySettings` ()).
    **kwargs
        Everything :class:`GraspExecutor` accepts (hand, sensing, tactile, seed, physics,
        table, closing, lift, ycb_dir, object_xy, object_yaw).
    """

    def __init__(self, obj: ObjectModel | str | Path, *, arm: ArmSpec | None = None,
                 capability: CapabilitySpec | CapabilityMap | None = None,
                 feasibility: FeasibilitySettings | None = None, **kwargs: object) -> None:
        self.arm_spec = arm or ArmSpec()
        self._capability = capability
        self.feasibility = feasibility or FeasibilitySettings()
        super().__init__(obj, **kwargs)  # type: ignore[arg-type]

    def _build(self, object_xy: tuple[float, float], object_yaw: float) -> None:
        super()._build(object_xy, object_yaw)
        palm_thickness = self.hand_spec.palm_size[2]
        if isinstance(self._capability, CapabilityMap):
            self.capability_map = self._capability
        else:
            self.capability_map = capability_map_for(self.arm_spec, self.table_spec,
                                                     palm_thickness, self._capability)
        # The free-hand world was saved without the arm: add it and save again.
        assert self._state is not None
        self._state.remove()
        self.arm = Arm(self.client, self.arm_spec, self.table_spec, palm_thickness)
        # The palm is bolted to the flange: their faces touch by construction.
        p.setCollisionFilterPair(self.arm.body, self.hand.body, self.arm.flange_link, -1, 0,
                                 physicsClientId=self.client)
        self.gate = FeasibilityGate(self.arm, self.capability_map, [self.table],
                                    self.feasibility, hand=self.hand.body)
        self._state = SavedState(self.client)

    # ------------------------------------------------------------------ internals
    def _hold_arm(self, q: np.ndarray) -> None:
        p.setJointMotorControlArray(
            self.arm.body, self.arm.joints, p.POSITION_CONTROL, targetPositions=q.tolist(),
            forces=[ARM_JOINT_FORCE] * len(self.arm.joints), physicsClientId=self.client,
        )

    def _arm_object_links(self, tolerance: float) -> list[str]:
        points = p.getClosestPoints(self.arm.body, self.object, 0.0, physicsClientId=self.client)
        links = sorted({row[3] for row in points if row[8] < -tolerance})
        return [p.getJointInfo(self.arm.body, link, physicsClientId=self.client)[12].decode()
                if link >= 0 else "arm_base" for link in links]

    def _approach_collisions(self, path: tuple[np.ndarray, ...]) -> tuple[str, ...]:
        """Hand and arm links that penetrate the object on the approach (pose included)."""
        tolerance = self.closing.penetration_tolerance
        hit: list[str] = []
        for q in path:
            self.arm.set_joints(q)
            self.gate.place_hand()
            for name in [*self._colliding_links(), *self._arm_object_links(tolerance)]:
                if name not in hit:
                    hit.append(name)
        return tuple(hit)

    def _execute(self, pose: GraspPose, lift: bool) -> dict[str, object]:
        assert self._state is not None
        self._state.restore()
        hand = self.hand
        hand.reset_joints(self.hand_spec.preshape_angles)
        frame = pose_frame(pose)
        result = self.gate.check(frame)
        if not result.feasible:
            return {"feasible": False, "infeasible_reason": result.reason}
        assert result.solution is not None
        q = result.solution.q
        # The pose itself first: penetration there is what n_j measures.
        self.arm.set_joints(q)
        self.gate.place_hand()
        colliding = self._colliding_links() or self._approach_collisions(result.path)
        self.arm.set_joints(q)
        palm = self.arm.palm_frame()
        hand.reset_palm(palm[:3, 3], matrix_to_quaternion(palm[:3, :3]))
        hand.reset_joints(self.hand_spec.preshape_angles)
        if colliding:
            return {"feasible": True, "colliding_links": tuple(colliding),
                    "joint_angles": hand.joint_angles()}
        # restoreState keeps neither motor commands nor constraint targets: issue them again.
        move_palm(hand, self.constraint, palm[:3, 3], matrix_to_quaternion(palm[:3, :3]))
        hand.disable_velocity_motors()
        self._hold_arm(q)
        self._grasp_q = q
        return self._close_and_record(pose, lift)

    def _lift_path(self, pose: GraspPose) -> list[np.ndarray] | None:
        """Arm configurations raising the palm by the lift height, or ``None``."""
        frame = pose_frame(pose)
        path = [self._grasp_q]
        for k in range(1, LIFT_WAYPOINTS + 1):
            waypoint = frame.copy()
            waypoint[2, 3] += self.lift_settings.height * k / LIFT_WAYPOINTS
            solution = self.arm.solve_ik(waypoint, first_seeds=path[-1])
            if solution is None or np.max(np.abs(solution.q - path[-1])) > (
                    self.feasibility.max_joint_step):
                return None
            path.append(solution.q)
        return path

    def _lift(self, pose: GraspPose, law: ClosingLaw, t: float,
              accumulator: ContactAccumulator) -> LiftResult:
        settings = self.lift_settings
        if not any(c.force > 0.0 for c in accumulator.contacts(self.hand)):
            return LiftResult(success=False, rise=0.0, slip=0.0, reason="not_grasped")
        # Plan with a scratch copy of the arm state: IK moves the joints, so save and restore.
        current = self.arm.joint_angles()
        velocities = [state[1] for state in p.getJointStates(self.arm.body, self.arm.joints,
                                                               physicsClientId=self.client)]
        path = self._lift_path(pose)
        for joint, angle, velocity in zip(self.arm.joints, current, velocities, strict=True):
            p.resetJointState(self.arm.body, joint, float(angle), velocity,
                              physicsClientId=self.client)
        if path is None:
            return LiftResult(success=False, rise=0.0, slip=0.0, reason="arm_cannot_lift")
        start_world = self._object_position()
        start_palm = self._palm_frame_position(start_world)
        dt = self.physics.time_step
        raise_steps = self.physics.steps(settings.duration)
        total = raise_steps + self.physics.steps(settings.hold_time)
        segments = len(path) - 1
        for step in range(total):
            s = min(1.0, (step + 1) / raise_steps) * segments
            index = min(int(s), segments - 1)
            target = path[index] + (s - index) * (path[index + 1] - path[index])
            self._hold_arm(target)
            palm = self.arm.palm_frame()
            move_palm(self.hand, self.constraint, palm[:3, 3], matrix_to_quaternion(palm[:3, :3]))
            self._step(law, t)
            t += dt
            if step % 20 == 0:
                self._check(self._object_position())
        return self._judge_lift(start_world, start_palm)

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240,
               closed: bool = True) -> bytes:
        """PNG of two TinyRenderer views of the arm-mounted hand at ``pose``."""
        from graspbo.sim.render import render_views

        if closed:
            self.execute(pose)
        else:
            assert self._state is not None
            self._state.restore()
            self.gate.check(pose_frame(pose))
        target = (self._rest_position + pose.position) / 2.0
        return render_views(self.client, target, width=width, height=height, distance=0.6)


__all__ = ["ArmExecutor", "pose_frame"]
