"""A robot's report -> the :class:`GraspOutcome` the evaluation functions score.

The conversion is the robot-side counterpart of the simulator's executor: both produce an
outcome with ``sensing="tactile"`` whose contacts were rebuilt from taxel readings, so the same
evaluation function scores a simulated and a real grasp.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graspbo.grasp.contact import Contact
from graspbo.outcome import GraspOutcome
from graspbo.robot.report import RobotReport
from graspbo.robot.taxels import TaxelLayout, patch_contact, point_jacobian


class ReportError(ValueError):
    """A report that does not fit the hand it claims to come from; ``field`` names the culprit."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


def check_report(report: RobotReport, layout: TaxelLayout, n_fingers: int) -> None:
    """Refuse a report whose fingertips do not match the hand's layout.

    Raises
    ------
    ReportError
        Another finger count than 0 or ``n_fingers``, or taxels of another shape than
        ``layout.shape``.
    """
    count = len(report.fingertips)
    if count not in (0, n_fingers):
        raise ReportError(
            "fingertips", f"expected {n_fingers} fingertip readings (or none), got {count}"
        )
    for index, tip in enumerate(report.fingertips):
        if tip.taxels.shape != layout.shape:
            raise ReportError(
                f"fingertips.{index}.taxels",
                f"expected shape {list(layout.shape)} (rows, cols, axes), got "
                f"{list(tip.taxels.shape)}",
            )


def tactile_contacts(
    report: RobotReport, layout: TaxelLayout
) -> tuple[tuple[Contact, ...], np.ndarray | None]:
    """The fingertip contacts of a report and their position Jacobian.

    Returns
    -------
    contacts : tuple of Contact
        One per fingertip with active taxels, in finger order (``finger`` is the index).
    jacobian : ndarray, shape (3k, n_q) or None
        Rows ``3i:3i+3`` are the position Jacobian of contact ``i``; ``None`` when there are no
        contacts or a contributing fingertip reported no Jacobian.
    """
    contacts: list[Contact] = []
    rows: list[np.ndarray] = []
    missing_jacobian = False
    for finger, tip in enumerate(report.fingertips):
        contact = patch_contact(tip.taxels, tip.position, tip.orientation, layout,
                                finger=finger, link=f"fingertip{finger}")
        if contact is None:
            continue
        contacts.append(contact)
        if tip.jacobian is None:
            missing_jacobian = True
        else:
            rows.append(point_jacobian(tip.jacobian, tip.position, contact.position))
    if not contacts or missing_jacobian:
        return tuple(contacts), None
    return tuple(contacts), np.vstack(rows)


def report_to_outcome(
    report: RobotReport,
    *,
    layout: TaxelLayout,
    n_fingers: int,
    object_center: ArrayLike,
    torque_scale: float,
) -> GraspOutcome:
    """Turn a robot's report into the outcome the evaluation functions score.

    Parameters
    ----------
    report : RobotReport
        What the robot measured.
    layout : TaxelLayout
        The fingertip patches' geometry and contact threshold.
    n_fingers : int
        Fingers of the hand (expected number of fingertip readings).
    object_center : array_like, shape (3,)
        The object centre to use when the report does not measure one, world frame.
    torque_scale : float
        The object's characteristic radius for the wrench metrics, metres.

    Raises
    ------
    ReportError
        When the report does not match the layout (:func:`check_report`).
    """
    check_report(report, layout, n_fingers)
    reason = report.infeasible_reason
    center = report.object_center if report.object_center is not None else object_center
    center_array = np.asarray(center, dtype=float)
    if reason is not None:
        return GraspOutcome(
            feasible=False,
            infeasible_reason=reason,
            sensing="tactile",
            object_center=center_array,
            torque_scale=float(torque_scale),
            joint_angles=report.joint_angles,
            wall_time=report.wall_time,
        )
    contacts, jacobian = tactile_contacts(report, layout)
    taxels = (np.stack([tip.taxels for tip in report.fingertips])
              if report.fingertips else None)
    return GraspOutcome(
        feasible=True,
        colliding_links=report.colliding_links,
        tactile_contacts=contacts,
        tactile_jacobian=jacobian,
        taxels=taxels,
        tactile_contact_points=(None if taxels is None
                                else int(np.count_nonzero(taxels[..., 2] >= layout.threshold))),
        lift=report.lift,
        failure=report.failure,
        sensing="tactile",
        object_center=center_array,
        torque_scale=float(torque_scale),
        joint_angles=report.joint_angles,
        wall_time=report.wall_time,
    )
