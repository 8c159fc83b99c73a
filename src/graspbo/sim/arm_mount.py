"""What the arm mounts of every engine share: the gate, its verdicts, the placement and the IK
paths of the lift.

:class:`GatedArmMount` is the engine-neutral half of an arm mount
(:class:`graspbo.sim.mounts.ArmMount` in PyBullet,
:class:`graspbo.engines.mujoco.mounts.MujocoArmMount` in MuJoCo): it remembers the
feasibility gate's recent verdicts, turns a verdict into a :class:`Placement` (the hand links
penetrating the object counted, an arm link in the object or any link on the approach making
the pose infeasible) and plans the arm's joint path through palm frames with the IK. An engine
says how its arm is posed, whether an arm link is in the object, how the posed arm is made
ready to close and how a plan leaves the arm's state.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, Protocol, TypeVar

import numpy as np

from graspbo.outcome import GraspPose
from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilityResult, FeasibilitySettings
from graspbo.sim.arm.robot import Arm, ArmSpec
from graspbo.sim.transport import carry_candidates
from graspbo.sim.world import TableSpec
from graspbo.transforms import pose_transform

#: Number of IK waypoints of the arm's lift path.
LIFT_WAYPOINTS = 5
#: Gate verdicts an arm mount remembers (the poses checked since the last executions).
GATE_MEMORY = 256

#: The arm's joint angles at a fraction (0 to 1) of a path.
JointMotion = Callable[[float], np.ndarray]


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


class ArmScene(Protocol):
    """What an arm mount asks of its engine's scene."""

    def restore(self) -> None:
        """Return to the saved state."""
        ...

    def colliding_links(self, tolerance: float) -> tuple[str, ...]:
        """Names of the hand links penetrating the object by more than ``tolerance``."""
        ...


SceneT = TypeVar("SceneT", bound=ArmScene)


def pose_frame(pose: GraspPose) -> np.ndarray:
    """World palm pose (4, 4) of a :class:`GraspPose`."""
    return pose_transform(pose.position, pose.orientation)


def resolve_capability(capability: CapabilitySpec | CapabilityMap | None, arm: ArmSpec,
                       table: TableSpec, palm_thickness: float) -> CapabilityMap:
    """``capability`` when it is a map, else the map of that spec (default
    ``CapabilitySpec()``) for the arm, its table and the palm, from the cache (or built)."""
    if isinstance(capability, CapabilityMap):
        return capability
    return capability_map_for(arm, table, palm_thickness, capability)


def lift_waypoints(pose: GraspPose, height: float) -> np.ndarray:
    """The palm frames (:data:`LIFT_WAYPOINTS`, 4, 4) raising ``pose`` evenly by ``height``,
    the last at the full height."""
    waypoints = np.repeat(pose_frame(pose)[None], LIFT_WAYPOINTS, axis=0)
    waypoints[:, 2, 3] += height * np.arange(1, LIFT_WAYPOINTS + 1) / LIFT_WAYPOINTS
    return waypoints


def ik_path(arm: Arm, start: np.ndarray, frames: np.ndarray,
            max_joint_step: float) -> list[np.ndarray] | None:
    """Arm configurations from ``start`` through the palm ``frames`` (each IK seeded by the one
    before), or ``None`` when a frame has no solution or a joint would move by more than
    ``max_joint_step`` (the arm would jump). The IK moves ``arm``'s joints."""
    path = [start]
    for waypoint in frames:
        solution = arm.solve_ik(waypoint, first_seeds=path[-1])
        if solution is None or np.max(np.abs(solution.q - path[-1])) > max_joint_step:
            return None
        path.append(solution.q)
    return path


def joint_motion(path: list[np.ndarray]) -> JointMotion:
    """The joint angles at a fraction of ``path``, interpolated linearly between its
    configurations."""
    segments = len(path) - 1

    def at(fraction: float) -> np.ndarray:
        s = fraction * segments
        index = min(int(s), segments - 1)
        return path[index] + (s - index) * (path[index + 1] - path[index])

    return at


class GatedArmMount(ABC, Generic[SceneT]):
    """The hand on an arm whose poses pass the feasibility gate, in an engine's scene.

    Parameters
    ----------
    feasibility : FeasibilitySettings or None
        Map threshold, stand-off and approach steps (default :class:`FeasibilitySettings` ()).

    A subclass sets :attr:`gate` (the gate of its arm in its scene) before the first placement.
    """

    gate: FeasibilityGate

    def __init__(self, feasibility: FeasibilitySettings | None = None) -> None:
        self.feasibility = feasibility or FeasibilitySettings()
        # The gate's verdicts of recent poses: a pose is checked before it is executed, and the
        # gate's IK search is the expensive part of both.
        self._verdicts: dict[bytes, FeasibilityResult] = {}

    @abstractmethod
    def _pose_arm(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` at rest, the palm on its flange, and update the contacts
        (no step)."""

    @abstractmethod
    def _arm_in_object(self, scene: SceneT, tolerance: float) -> bool:
        """True when an arm link penetrates the object by more than ``tolerance``."""

    @abstractmethod
    def _ready(self, scene: SceneT, q: np.ndarray) -> None:
        """Put the arm at ``q``, the open hand on its flange, servoed there to close."""

    @abstractmethod
    def _plan(self, start: np.ndarray, frames: np.ndarray) -> list[np.ndarray] | None:
        """:func:`ik_path` from ``start`` through ``frames``, the scene's arm left as it was."""

    @abstractmethod
    def _arm_angles(self) -> np.ndarray:
        """The scene's arm joint angles now, radians."""

    def carry_plan(self, frames: np.ndarray) -> tuple[int, list[np.ndarray]] | None:
        """The first of :func:`~graspbo.sim.transport.carry_candidates` of ``frames`` whose
        whole path the IK can follow from the arm's configuration now (:meth:`_plan`, as the
        lift's path): its index in the list and its joint path, or ``None`` when none can be
        followed. Planning only: the arm's state is left as it was."""
        start = self._arm_angles()
        for index, candidate in enumerate(carry_candidates(frames)):
            path = self._plan(start, candidate[1:])
            if path is not None:
                return index, path
        return None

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
            self._pose_arm(result.solution.q)
        return result

    def _approach_collision(self, scene: SceneT, path: tuple[np.ndarray, ...],
                            tolerance: float) -> bool:
        """True when a hand or arm link penetrates the object on the way to the pose."""
        for q in path[:-1]:  # the last configuration is the pose itself
            self._pose_arm(q)
            if scene.colliding_links(tolerance) or self._arm_in_object(scene, tolerance):
                return True
        return False

    def _gated_placement(self, scene: SceneT, pose: GraspPose, tolerance: float) -> Placement:
        """Restore the scene and run the gate; on a feasible pose put the arm in its grasp
        configuration, ready to close.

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
        self._pose_arm(q)
        colliding = scene.colliding_links(tolerance)
        if self._arm_in_object(scene, tolerance):
            return Placement(infeasible_reason="arm_collision")
        if self._approach_collision(scene, result.path, tolerance):
            return Placement(infeasible_reason="approach_collision")
        self._ready(scene, q)
        return Placement(colliding_links=colliding, arm_q=q)

    def _start_collisions(self, scene: SceneT, pose: GraspPose,
                          tolerance: float) -> tuple[str, ...]:
        """The hand links penetrating the object by more than ``tolerance`` with the arm in
        the gate's configuration of ``pose`` (the ``n_j`` its execution would start with; none
        for a pose the gate rejects). Kinematic: the scene is restored, nothing stepped."""
        scene.restore()
        result = self._gate(pose_frame(pose))
        if not result.feasible or result.solution is None:
            return ()
        self._pose_arm(result.solution.q)
        return scene.colliding_links(tolerance)

    def _lift_motion(self, pose: GraspPose, placement: Placement,
                     height: float) -> JointMotion | str:
        """The joint motion of an IK path raising the palm of ``placement`` by ``height``
        (:func:`lift_waypoints`), or ``"arm_cannot_lift"``."""
        assert placement.arm_q is not None
        path = self._plan(placement.arm_q, lift_waypoints(pose, height))
        if path is None:
            return "arm_cannot_lift"
        return joint_motion(path)


__all__ = ["GATE_MEMORY", "LIFT_WAYPOINTS", "ArmScene", "GatedArmMount", "JointMotion",
           "Placement", "ik_path", "joint_motion", "lift_waypoints", "pose_frame",
           "resolve_capability"]
