"""The robot side of the optimization contract: anything that executes a pose into an outcome.

:class:`RobotAdapter` is the protocol the optimization loop needs from a producer of grasp
outcomes; the simulator's :class:`graspbo.sim.GraspExecutor` satisfies it, and so does
:class:`ReportingRobot`, which wraps a driver function returning :class:`RobotReport` s (a
Python robot interface, a ROS node's service call) and scores their taxel readings exactly as
the HTTP service does.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from graspbo.outcome import GraspOutcome, GraspPose
from graspbo.robot.convert import report_to_outcome
from graspbo.robot.report import RobotReport
from graspbo.robot.taxels import TaxelLayout

#: A robot driver: execute the pose (and a lift test when the flag is set), report what happened.
RobotDriver = Callable[[GraspPose, bool], RobotReport]


@runtime_checkable
class RobotAdapter(Protocol):
    """What the optimization loop needs from a robot or a simulator."""

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounding box ``(lower (3,), upper (3,))`` of the object, metres."""
        ...

    @property
    def object_center(self) -> np.ndarray:
        """The object centre the palm is aimed at, world frame, shape (3,)."""
        ...

    def execute(self, pose: GraspPose, *, lift: bool = False) -> GraspOutcome:
        """Execute ``pose`` (and a lift test when asked) and return what it produced."""
        ...


def box_radius(lower: ArrayLike, upper: ArrayLike, center: ArrayLike) -> float:
    """Largest distance from ``center`` to a corner of the box: an object radius bound, metres."""
    low, high = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                        for z in (low[2], high[2])])
    return float(np.linalg.norm(corners - np.asarray(center, dtype=float), axis=1).max())


class ReportingRobot:
    """A :class:`RobotAdapter` over a driver function that returns robot reports.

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
    ) -> None:
        self.driver = driver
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
