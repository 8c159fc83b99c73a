"""Real robots as producers of grasp outcomes: the adapter, robot reports and their
conversion to contacts (the inverse of the taxel model), and the study service's client.

``Client`` needs httpx when it is used (``pip install graspbo[service]``); the rest needs numpy
only.
"""

from __future__ import annotations

from graspbo.robot.adapter import (
    ReportingRobot,
    RobotCheck,
    RobotDriver,
    RobotSweep,
    box_radius,
)
from graspbo.robot.client import Client, NonFiniteError, ServiceCallError, read_token
from graspbo.robot.convert import ReportError, check_report, report_to_outcome, tactile_contacts
from graspbo.robot.report import FingertipReading, RobotReport
from graspbo.robot.taxels import TaxelLayout, patch_contact, point_jacobian, quaternion_matrix

__all__ = [
    "Client",
    "FingertipReading",
    "NonFiniteError",
    "ReportError",
    "ReportingRobot",
    "RobotCheck",
    "RobotDriver",
    "RobotReport",
    "RobotSweep",
    "ServiceCallError",
    "TaxelLayout",
    "box_radius",
    "check_report",
    "patch_contact",
    "point_jacobian",
    "quaternion_matrix",
    "read_token",
    "report_to_outcome",
    "tactile_contacts",
]
