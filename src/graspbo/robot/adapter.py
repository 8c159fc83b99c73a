"""A real robot as an :class:`graspbo.executor.Executor`: a driver function and its reports.

:class:`ReportingRobot` wraps a driver function returning :class:`RobotReport` s (a Python
robot interface, a ROS node's service call) and scores their taxel readings exactly as the HTTP
service does; an optional reachability function gives its cheap feasibility check.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from graspbo.executor import check_each, lift_of
from graspbo.grasp.normalization import MetricReferences, box_references
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult
from graspbo.robot.convert import report_to_outcome
from graspbo.robot.report import RobotReport
from graspbo.robot.taxels import TaxelLayout
from graspbo.transforms import quaternion_to_matrix

#: A robot driver: execute the pose (and a lift test when the flag is set), report what happened.
RobotDriver = Callable[[GraspPose, bool], RobotReport]
#: A robot's own reachability test: why a pose cannot be executed, or ``None``.
RobotCheck = Callable[[GraspPose], str | None]
#: Whether the hand closing freely at each pose would come near the object (the gate's closing
#: sweep, :class:`~graspbo.executor.ClosingQueries`), shape (n,) bool.
RobotSweep = Callable[[Sequence[GraspPose]], np.ndarray]
#: Whether the open hand at each pose would start inside the object (the gate's start,
#: :class:`~graspbo.executor.StartQueries`), shape (n,) bool.
RobotStart = Callable[[Sequence[GraspPose]], np.ndarray]
#: Finger length of the project's CLASH hand model (proximal + distal phalanx), metres, assumed
#: when a robot does not say.
DEFAULT_FINGER_LENGTH = 0.095


def box_ray_distance(lower: np.ndarray, upper: np.ndarray, origin: np.ndarray,
                     direction: np.ndarray) -> float:
    """Distance along a ray to an axis-aligned box (slab method); 0 inside it, ``inf`` if missed."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (lower - origin) / direction
        t2 = (upper - origin) / direction
    near = np.nanmax(np.minimum(t1, t2))
    far = np.nanmin(np.maximum(t1, t2))
    if far < max(near, 0.0):
        return float("inf")
    return float(max(near, 0.0))


def box_radius(lower: ArrayLike, upper: ArrayLike, center: ArrayLike) -> float:
    """Largest distance from ``center`` to a corner of the box: an object radius bound, metres."""
    low, high = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])])
    return float(np.linalg.norm(corners - np.asarray(center, dtype=float), axis=1).max())


class ReportingRobot:
    """An :class:`graspbo.executor.Executor` over a driver function that returns robot reports.

    Parameters
    ----------
    driver : callable ``(pose, lift) -> RobotReport``
        Executes one pose on the robot.
    bounds_lower, bounds_upper : array_like, shape (3,)
        The object's bounding box in the world frame (e.g. from one depth view), metres.
    center : array_like, shape (3,)
        The object centre the palm is aimed at, world frame.
    layout : TaxelLayout
        The fingertip patches, default :class:`TaxelLayout` ().
    n_fingers : int
        Fingers of the hand, default 3.
    torque_scale : float or None
        The object's radius for the wrench metrics; default the distance from ``center`` to the
        farthest bounding-box corner.
    check : callable ``pose -> reason or None``, optional
        The robot's own reachability test (e.g. its IK and collision checker); without one,
        every pose counts as feasible until executed.
    sweep : callable ``poses -> bool array``, optional
        Whether the hand closing freely at each pose would come near the object (e.g. from a
        simulator of the robot, ``SimExecutor.closing_reaches``): the gate skips the poses
        where it would not; without one, every pose counts as reaching.
    start : callable ``poses -> bool array``, optional
        Whether the open hand at each pose would start inside the object (e.g. from a
        simulator of the robot, ``SimExecutor.starts_in_object``): the gate skips those poses;
        without one, every pose counts as starting clear.
    finger_length : float
        Length of the hand's fingers, metres (sizes the pose space).
    open_reach : float or None
        How far beyond the palm the open hand's fingertips reach along its approach axis,
        metres (the search's surface prior tries palms within it of the object first);
        default ``finger_length`` (fingers that open straight).
    uni_reference : float
        The hand's largest uniformity (sigma_min / sigma_max of one finger's contact Jacobian),
        which normalizes Q_uni to 1; default 1 (the raw ratio).
    references : MetricReferences or None
        Metric references to use instead of those from the bounding box (e.g. computed from
        the object's mesh by the simulator).
    """

    def __init__(
        self,
        driver: RobotDriver,
        *,
        bounds_lower: ArrayLike,
        bounds_upper: ArrayLike,
        center: ArrayLike,
        layout: TaxelLayout | None = None,
        n_fingers: int = 3,
        torque_scale: float | None = None,
        check: RobotCheck | None = None,
        sweep: RobotSweep | None = None,
        start: RobotStart | None = None,
        finger_length: float = DEFAULT_FINGER_LENGTH,
        open_reach: float | None = None,
        uni_reference: float = 1.0,
        references: MetricReferences | None = None,
    ) -> None:
        self.driver = driver
        self._check = check
        self._sweep = sweep
        self._start = start
        self.finger_length = float(finger_length)
        self.open_reach = self.finger_length if open_reach is None else float(open_reach)
        self.uni_reference = float(uni_reference)
        self.references = references
        self._bounds = (np.array(bounds_lower, dtype=float), np.array(bounds_upper, dtype=float))
        self._center = np.array(center, dtype=float)
        self.layout = layout or TaxelLayout()
        self.n_fingers = int(n_fingers)
        self.torque_scale = (box_radius(*self._bounds, self._center) if torque_scale is None
                             else float(torque_scale))

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The object's bounding box ``(lower, upper)``, world frame."""
        return self._bounds[0].copy(), self._bounds[1].copy()

    @property
    def object_center(self) -> np.ndarray:
        """The object centre, world frame."""
        return self._center.copy()

    def execute(self, pose: GraspPose, *, lift: bool = False) -> GraspOutcome:
        """Run the driver on ``pose`` and convert its report."""
        report = self.driver(pose, lift)
        return report_to_outcome(report, layout=self.layout, n_fingers=self.n_fingers,
                                 object_center=self._center, torque_scale=self.torque_scale)

    def metric_references(self, mu: float, edges: int) -> MetricReferences:
        """The given references, else those of the object's bounding box (all a robot may
        know of the object)."""
        if self.references is not None:
            return self.references
        lower, upper = self._bounds
        return box_references(lower, upper, self._center, torque_scale=self.torque_scale,
                              mu=mu, edges=edges, uni=self.uni_reference)

    def check(self, pose: GraspPose) -> str | None:
        """The robot's reachability verdict of ``pose`` (``None`` without a check function)."""
        return None if self._check is None else self._check(pose)

    def check_many(self, poses: Sequence[GraspPose]) -> list[str | None]:
        """:meth:`check` of every pose, in order."""
        return check_each(self, poses)

    def closing_reaches(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """The sweep's verdicts of ``poses`` (every pose reaches without a sweep function)."""
        if self._sweep is None:
            return np.ones(len(poses), dtype=bool)
        return np.asarray(self._sweep(poses), dtype=bool)

    def starts_in_object(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """The start function's verdicts of ``poses`` (every pose starts clear without one)."""
        if self._start is None:
            return np.zeros(len(poses), dtype=bool)
        return np.asarray(self._start(poses), dtype=bool)

    def surface_distances(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Distance from each palm along its approach axis to the object's bounding box."""
        lower, upper = self._bounds
        return np.array([box_ray_distance(lower, upper, pose.position,
                                          quaternion_to_matrix(pose.orientation)[:, 2])
                         for pose in poses])

    def lift(self, pose: GraspPose) -> LiftResult:
        """Execute ``pose`` with a lift test on the robot."""
        return lift_of(self.execute(pose, lift=True), unreported="not_reported")

    def close(self) -> None:
        """Nothing to release: the driver belongs to the caller."""
