"""The executor contract: what the optimization needs from whatever executes grasp poses.

A simulator (:class:`graspbo.sim.executor.SimExecutor`, free hand or hand on the arm), the
perturbed "real" world that wraps it, and a real robot's adapter
(:class:`graspbo.robot.adapter.ReportingRobot`) all implement :class:`Executor`; the loop, the
campaigns and the service only ever see this protocol. What only some executors can do is an
optional capability callers test for (``isinstance``): :class:`SurfaceQueries` (the search's
surface prior), :class:`ClosingQueries` (the gate's closing sweep), :class:`StartQueries`
(the gate's start clear of the object), :class:`ReportsRest` (the settled object's pose) and
:class:`Renders` (pictures). What every implementation would write
the same way is written once here: :func:`check_each`, :func:`lift_of`, :func:`object_rest`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from graspbo.grasp.normalization import MetricReferences
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult, RestPose


@runtime_checkable
class Executor(Protocol):
    """Executes palm poses around one object and reports what happened.

    ``check`` is the cheap part of the contract: the feasibility verdict (Q_c) of a pose
    without closing the hand (for an arm: capability map, inverse kinematics, workbench and
    self collision, the approach; for a free hand: the open hand touching the table), so an
    optimizer can skip poses that cannot be executed.
    """

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box ``(lower (3,), upper (3,))`` of the object, metres."""
        ...

    @property
    def object_center(self) -> np.ndarray:
        """The object centre the palm is aimed at, world frame, shape (3,)."""
        ...

    @property
    def finger_length(self) -> float:
        """Length of the hand's fingers, palm to tip, metres (sizes the pose space)."""
        ...

    def metric_references(self, mu: float, edges: int) -> MetricReferences:
        """The raw metric values that normalize to 1 for this object and hand, under the
        friction model ``mu``, ``edges`` (:mod:`graspbo.grasp.normalization`)."""
        ...

    def check(self, pose: GraspPose) -> str | None:
        """Why ``pose`` is infeasible (an :data:`graspbo.outcome.INFEASIBLE_REASONS` entry),
        or ``None`` when it can be executed."""
        ...

    def check_many(self, poses: Sequence[GraspPose]) -> list[str | None]:
        """:meth:`check` of every pose, in order."""
        ...

    def execute(self, pose: GraspPose, *, lift: bool = False) -> GraspOutcome:
        """Execute ``pose`` (and a lift test when asked) and return what it produced."""
        ...

    def lift(self, pose: GraspPose) -> LiftResult:
        """Execute ``pose`` and lift: the lift test's result."""
        ...

    def close(self) -> None:
        """Release what the executor holds (idempotent)."""
        ...


@runtime_checkable
class SurfaceQueries(Protocol):
    """An executor that knows where the object's surface is along a palm's approach axis (the
    gated search's prior; without it the search starts from plain Sobol points)."""

    @property
    def open_reach(self) -> float:
        """How far beyond the palm the open hand's fingertips reach along its approach axis,
        metres: a palm nearer the surface than this can touch it."""
        ...

    def surface_distances(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Distance from each palm along its approach axis to the object's surface, metres
        (``inf`` when the axis misses the object): a prior on which poses can touch it."""
        ...


@runtime_checkable
class ClosingQueries(Protocol):
    """An executor that can sweep its hand's free closing at a pose without executing it (a
    simulator): the gated search skips the poses whose closing would touch nothing."""

    def closing_reaches(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Whether the hand closing freely at each pose would come near the object, shape
        (n,) bool; ``False`` only where an execution could touch nothing (scored 0 by every
        objective)."""
        ...


@runtime_checkable
class StartQueries(Protocol):
    """An executor that can tell, without executing, whether its open hand would start inside
    the object at a pose (a simulator): the gated search skips those poses, which a robot
    cannot be brought to without pushing into the object."""

    def starts_in_object(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Whether the open hand at each pose penetrates the object (``n_j > 0`` before
        closing), shape (n,) bool."""
        ...


@runtime_checkable
class ReportsRest(Protocol):
    """An executor that knows the pose its object settled in (a simulator): another engine's
    world of the same object starts from it (:class:`graspbo.world.ObjectSpec`'s ``rest``)."""

    @property
    def object_rest(self) -> RestPose:
        """The settled object's centre of mass and base frame orientation."""
        ...


def object_rest(executor: object) -> RestPose | None:
    """Where ``executor``'s object rests, or ``None`` when it cannot say (a real robot)."""
    return executor.object_rest if isinstance(executor, ReportsRest) else None


@runtime_checkable
class Renders(Protocol):
    """An executor that can picture a grasp (a simulator; a robot's pictures come from its own
    cameras)."""

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240) -> bytes:
        """A PNG picture of the grasp of ``pose``."""
        ...


def check_each(executor: Executor, poses: Sequence[GraspPose]) -> list[str | None]:
    """``executor.check`` of every pose, in order: the batch check of an executor with no
    faster way to check many."""
    return [executor.check(pose) for pose in poses]


def lift_of(outcome: GraspOutcome, *, unreported: str) -> LiftResult:
    """The lift test's result of an execution made with a lift (``outcome``): its lift, or,
    when none was made, a failed lift naming why (the pose was infeasible, the execution
    failed, or ``unreported``: the executor's own reason, e.g. the hand started in collision)."""
    if outcome.lift is not None:
        return outcome.lift
    return LiftResult(success=False, rise=0.0, slip=0.0,
                      reason=outcome.infeasible_reason or outcome.failure or unreported)


__all__ = ["ClosingQueries", "Executor", "Renders", "ReportsRest", "StartQueries",
           "SurfaceQueries", "check_each", "lift_of", "object_rest"]
