"""The feasibility gate Q_c of a palm pose for the hand on the arm.

In order, a pose is infeasible when (reason in ``GraspOutcome.infeasible_reason``):

1. ``"outside_capability_map"``: the capability map's index of the pose is below a threshold;
2. ``"no_ik"``: no verified inverse-kinematics solution exists within the joint limits (also
   when the straight approach from the stand-off cannot be followed by the arm);
3. ``"workbench_collision"``: the arm or the hand touches the table or the pedestal at the pose;
4. ``"self_collision"``: two non-adjacent arm links, or the hand and an arm link other than the
   flange link, touch;
5. ``"approach_collision"``: such a collision occurs on the pre-grasp approach, the straight
   line along the palm's approach axis from a stand-off (default 8 cm) to the pose.

Collisions of the hand or arm with the *object* are not part of this gate (the executor counts
them), because penetration of the object is scored by the evaluation functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from graspbo.sim.arm.capability_map import CapabilityMap
from graspbo.sim.arm.robot import Arm, IKSolution
from graspbo.sim.bullet import CONTACT_LINK_B
from graspbo.sim.bullet import pybullet as p
from graspbo.transforms import invert_transform, matrix_to_quaternion


@dataclass(frozen=True)
class FeasibilitySettings:
    """Parameters of the gate.

    Parameters
    ----------
    map_threshold : float
        Smallest capability-map index (:meth:`CapabilityMap.pose_index`) of a pose that goes on
        to IK; default 0.5.
    standoff : float
        Distance of the pre-grasp pose behind the grasp pose along the approach axis, metres;
        default 0.08. Zero disables the approach check.
    approach_step : float
        Spacing of the checked configurations along the approach, metres; default 0.02.
    max_joint_step : float
        Largest change of any joint between consecutive approach configurations, radians;
        default 0.5. A larger jump means IK switched branches: the straight approach cannot be
        followed.
    collision_margin : float
        Distance below which two bodies count as colliding, metres; default 0 (touching or
        penetrating).
    """

    map_threshold: float = 0.5
    standoff: float = 0.08
    approach_step: float = 0.02
    max_joint_step: float = 0.5
    collision_margin: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.map_threshold <= 1.0:
            raise ValueError(f"map_threshold must be in [0, 1], got {self.map_threshold}")
        if self.standoff < 0.0 or self.approach_step <= 0.0 or self.max_joint_step <= 0.0:
            raise ValueError("standoff must be >= 0; approach_step and max_joint_step > 0")
        if self.collision_margin < 0.0:
            raise ValueError(f"collision_margin must be >= 0, got {self.collision_margin}")

    def approach_offsets(self) -> np.ndarray:
        """Distances behind the pose of the approach configurations, from the pose outward."""
        if self.standoff == 0.0:
            return np.zeros(0)
        count = max(1, math.ceil(self.standoff / self.approach_step - 1e-9))
        return np.linspace(self.standoff / count, self.standoff, count)


@dataclass(frozen=True, eq=False)
class FeasibilityResult:
    """What the gate found for one pose.

    ``path`` holds the approach configurations from the stand-off to the grasp pose (the last
    one is ``solution.q``); it is empty when the gate stopped before the approach.
    """

    feasible: bool
    reason: str | None = None
    map_index: float = 0.0
    solution: IKSolution | None = None
    path: tuple[np.ndarray, ...] = field(default_factory=tuple)


def backed_off(frame: np.ndarray, distance: float) -> np.ndarray:
    """The palm pose moved ``distance`` back along its approach (z) axis."""
    moved = np.array(frame, dtype=float)
    moved[:3, 3] -= distance * moved[:3, 2]
    return moved


class FeasibilityGate:
    """Checks palm poses for the arm (and the hand it carries) beside the workbench.

    Parameters
    ----------
    arm : Arm
        The arm, loaded in the client of the world.
    capability_map : CapabilityMap
        The arm's map, built for the same arm, mount and palm mount.
    workbench : sequence of int
        Body ids of the table (the arm's pedestal is added automatically).
    settings : FeasibilitySettings
        Threshold, stand-off and steps.
    hand : int, optional
        Body id of the hand; it is moved with the flange for every check. Its finger joints
        are left as they are (set the open preshape).
    palm_offset : ndarray or None
        The palm frame in the hand's base frame, (4, 4) (:attr:`graspbo.sim.hand_body.HandBody.
        palm_offset`); ``None``: the base frame is the palm frame.
    """

    def __init__(self, arm: Arm, capability_map: CapabilityMap,
                 workbench: list[int] | tuple[int, ...],
                 settings: FeasibilitySettings | None = None, hand: int | None = None,
                 palm_offset: np.ndarray | None = None) -> None:
        self.arm = arm
        self._base_in_palm = None if palm_offset is None else invert_transform(palm_offset)
        self.map = capability_map
        self.settings = settings or FeasibilitySettings()
        self.workbench = [*workbench, arm.pedestal]
        self.hand = hand
        #: How far an IK solution within the arm's tolerances can move a point of the hand
        #: from where the exact pose puts it: position tolerance plus angle tolerance times the
        #: hand's reach from its palm origin.
        self.ik_slack = (arm.spec.position_tolerance
                         + arm.spec.angle_tolerance * _reach(hand, arm.client)
                         if hand is not None else 0.0)

    # --- collision queries in the current configuration ---------------------------------------

    def place_hand(self) -> None:
        """Move the hand's palm to the arm's current palm frame."""
        if self.hand is not None:
            self._put_hand(self.arm.palm_frame())

    def _put_hand(self, frame: np.ndarray) -> None:
        """Move the hand's palm to the world frame ``frame`` (4, 4)."""
        if self._base_in_palm is not None:
            frame = frame @ self._base_in_palm
        p.resetBasePositionAndOrientation(
            self.hand, frame[:3, 3].tolist(), _quaternion(frame), physicsClientId=self.arm.client)

    def _hand_within(self, body: int, distance: float) -> bool:
        """True when the hand comes closer than ``distance`` to ``body`` (negative: penetrates
        it deeper than ``-distance``)."""
        return bool(p.getClosestPoints(self.hand, body, distance,
                                       physicsClientId=self.arm.client))

    def touches_workbench(self) -> bool:
        """True when the arm (above its base) or the hand touches the table or the pedestal."""
        margin = self.settings.collision_margin
        for body in self.workbench:
            links = self.arm.links_touching(body, margin=margin)
            if body == self.arm.pedestal:
                links = [link for link in links if link != -1]  # the base stands on it
            if links:
                return True
            if self.hand is not None and self._hand_within(body, margin):
                return True
        return False

    def _hand_sinks_into_workbench_at(self, frame: np.ndarray) -> bool:
        """True when the hand alone, its palm at ``frame``, penetrates the table or the
        pedestal deeper than the arm's IK tolerance can move any point of it
        (:attr:`ik_slack`): then the hand of every IK solution of the pose touches the
        workbench, and the verdict is :meth:`touches_workbench`'s without the IK search."""
        if self.hand is None:
            return False
        self._put_hand(frame)
        return any(self._hand_within(body, -self.ik_slack) for body in self.workbench)

    def in_self_collision(self) -> bool:
        """True when arm links collide with each other, or the hand with an arm link."""
        margin = self.settings.collision_margin
        if self.arm.in_self_collision(margin=margin):
            return True
        if self.hand is None:
            return False
        for row in p.getClosestPoints(self.hand, self.arm.body, margin,
                                      physicsClientId=self.arm.client):
            if row[CONTACT_LINK_B] != self.arm.flange_link:  # the palm is bolted to the flange link
                return True
        return False

    def collision_reason(self) -> str | None:
        """``"workbench_collision"``, ``"self_collision"`` or ``None`` for the current state."""
        self.place_hand()
        if self.touches_workbench():
            return "workbench_collision"
        if self.in_self_collision():
            return "self_collision"
        return None

    # --- the gate ------------------------------------------------------------------------------

    def check(self, frame: np.ndarray) -> FeasibilityResult:
        """Run the gate on a world palm pose (4, 4).

        The arm (and hand) are left in the grasp configuration (for an infeasible pose with an
        IK solution, in the first solution found).
        """
        frame = np.asarray(frame, dtype=float)
        index = self.map.pose_index(frame)
        if index < self.settings.map_threshold:
            return FeasibilityResult(False, "outside_capability_map", index)
        if self._hand_sinks_into_workbench_at(frame):
            # whatever the arm does, its hand at the pose is in the workbench: no IK search
            return FeasibilityResult(False, "workbench_collision", index)
        # A redundant arm reaches most poses in many ways: try the IK solutions in seed order
        # and keep the first one that is free of collisions on the pose and on the approach;
        # if none is, report what stopped the first.
        first: FeasibilityResult | None = None
        for solution in self.arm.ik_solutions(frame, first_seeds=self.map.witness_for(frame)):
            reason = self.collision_reason()
            if reason is None:
                path = self._approach(frame, solution)
                if isinstance(path, str):
                    reason = path
                else:
                    self.arm.set_joints(solution.q)
                    self.place_hand()
                    return FeasibilityResult(True, None, index, solution, path)
            if first is None:
                first = FeasibilityResult(False, reason, index, solution)
        if first is None:
            return FeasibilityResult(False, "no_ik", index)
        if first.solution is None:
            raise AssertionError("an infeasible IK result is recorded with its solution")
        self.arm.set_joints(first.solution.q)
        self.place_hand()
        return first

    def _approach(self, frame: np.ndarray, solution: IKSolution) -> tuple[np.ndarray, ...] | str:
        """Configurations from the stand-off to the pose, or the reason the approach fails."""
        configurations = [solution.q]
        previous = solution.q
        for distance in self.settings.approach_offsets():
            waypoint = backed_off(frame, distance)
            step = self.arm.track(waypoint, previous)
            if step is None or np.max(np.abs(step.q - previous)) > self.settings.max_joint_step:
                return "no_ik"
            if self.collision_reason() is not None:
                return "approach_collision"
            configurations.append(step.q)
            previous = step.q
        return tuple(reversed(configurations))


def _reach(body: int, client: int) -> float:
    """Largest distance from the base of ``body`` to a corner of one of its links' boxes."""
    origin = np.array(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])
    corners = []
    for link in range(-1, p.getNumJoints(body, physicsClientId=client)):
        low, high = (np.array(c) for c in p.getAABB(body, link, physicsClientId=client))
        corners.extend([low, high])
    return float(np.max(np.linalg.norm(np.array(corners) - origin, axis=1)))


def _quaternion(frame: np.ndarray) -> list[float]:
    return matrix_to_quaternion(frame[:3, :3]).tolist()
