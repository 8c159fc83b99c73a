"""What a robot reports after executing one grasp pose, as plain validated data.

A report holds what a real arm-hand system measures: per fingertip the tared taxel readings and
the patch frame from forward kinematics (see :mod:`graspbo.robot.taxels` for the frame), the
finger joint angles, and flags for what went wrong. It converts to and from JSON-ready
dictionaries (the HTTP service's wire format).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspbo.outcome import FAILURE_REASONS, LiftResult
from graspbo.validation import finite_array

#: Upper bound on finger joints in a report (a guard against absurd payloads).
MAX_JOINTS = 64


@dataclass(frozen=True, eq=False)
class FingertipReading:
    """One fingertip patch: its readings and where it was.

    Parameters
    ----------
    taxels : array_like, shape (rows, cols, 3)
        Tared readings per taxel (x, y shear, z normal), newtons, patch frame.
    position : array_like, shape (3,)
        Patch frame origin, world frame, metres.
    orientation : array_like, shape (4,)
        Patch frame orientation, world frame, unit quaternion ``(x, y, z, w)``.
    jacobian : array_like, shape (6, n_q) or None
        Geometric Jacobian of the patch frame (linear rows for its origin, then angular rows),
        world frame, w.r.t. the finger joints in the order of the report's joint angles.
        Needed for the uniformity metric; ``None`` scores it 0.
    """

    taxels: np.ndarray
    position: np.ndarray
    orientation: np.ndarray
    jacobian: np.ndarray | None = None

    def __post_init__(self) -> None:
        taxels = finite_array(self.taxels, None, "taxels")
        if taxels.ndim != 3 or taxels.shape[2] != 3:
            raise ValueError(f"taxels must have shape (rows, cols, 3), got {taxels.shape}")
        object.__setattr__(self, "taxels", taxels)
        object.__setattr__(self, "position", finite_array(self.position, (3,), "position"))
        orientation = finite_array(self.orientation, (4,), "orientation")
        norm = float(np.linalg.norm(orientation))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"orientation must be a unit quaternion (x, y, z, w), norm {norm:g}")
        object.__setattr__(self, "orientation", orientation)
        if self.jacobian is not None:
            jacobian = finite_array(self.jacobian, None, "jacobian")
            if jacobian.ndim != 2 or jacobian.shape[0] != 6:
                raise ValueError(f"jacobian must have shape (6, n_joints), got {jacobian.shape}")
            object.__setattr__(self, "jacobian", jacobian)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (inverse: :meth:`from_dict`)."""
        return {
            "taxels": self.taxels.tolist(),
            "position": self.position.tolist(),
            "orientation": self.orientation.tolist(),
            "jacobian": None if self.jacobian is None else self.jacobian.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FingertipReading:
        """Rebuild from :meth:`to_dict` output."""
        return cls(taxels=data["taxels"], position=data["position"],
                   orientation=data["orientation"], jacobian=data.get("jacobian"))


@dataclass(frozen=True, eq=False)
class RobotReport:
    """Everything the robot measured while executing one pose.

    Parameters
    ----------
    fingertips : sequence of FingertipReading
        One reading per finger in the hand's finger order, or none at all when the hand never
        closed on the object (infeasible pose, collision before closing).
    joint_angles : array_like, shape (n_q,)
        Finger joint angles after closing, radians (at most :data:`MAX_JOINTS`).
    reachable : bool
        The arm reached the pose (inverse kinematics found, inside the workspace).
    workbench_collision : bool
        The hand or arm touched the workbench.
    colliding_links : sequence of str
        Hand links in collision with the object at the pose before closing (``n_j``).
    failure : str or None
        One of :data:`graspbo.outcome.FAILURE_REASONS` when the execution ended early
        (e.g. ``"object_lost"`` when the object was knocked over).
    lift : LiftResult or None
        Result of a lift test, when one was run.
    object_center : array_like, shape (3,) or None
        The object's centre after closing, world frame, when the robot measures it (vision,
        motion capture); ``None`` uses the study's centre.
    wall_time : float
        Seconds the execution took, ``>= 0``.
    """

    fingertips: tuple[FingertipReading, ...] = ()
    joint_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reachable: bool = True
    workbench_collision: bool = False
    colliding_links: tuple[str, ...] = ()
    failure: str | None = None
    lift: LiftResult | None = None
    object_center: np.ndarray | None = None
    wall_time: float = 0.0

    def __post_init__(self) -> None:
        tips = tuple(self.fingertips)
        if not all(isinstance(tip, FingertipReading) for tip in tips):
            raise ValueError("fingertips must be FingertipReading objects")
        object.__setattr__(self, "fingertips", tips)
        joints = finite_array(self.joint_angles, None, "joint_angles").reshape(-1)
        if joints.size > MAX_JOINTS:
            raise ValueError(f"joint_angles has {joints.size} entries, at most {MAX_JOINTS}")
        object.__setattr__(self, "joint_angles", joints)
        for index, tip in enumerate(tips):
            if tip.jacobian is not None and tip.jacobian.shape[1] != joints.size:
                raise ValueError(
                    f"fingertips[{index}].jacobian has {tip.jacobian.shape[1]} columns but the "
                    f"report has {joints.size} joint angles"
                )
        shapes = {tip.taxels.shape for tip in tips}
        if len(shapes) > 1:
            raise ValueError(f"every fingertip must have the same taxel shape, got {shapes}")
        links = tuple(str(link) for link in self.colliding_links)
        object.__setattr__(self, "colliding_links", links)
        if self.failure is not None and self.failure not in FAILURE_REASONS:
            raise ValueError(f"failure must be one of {FAILURE_REASONS}, got {self.failure!r}")
        if self.object_center is not None:
            center = finite_array(self.object_center, (3,), "object_center")
            object.__setattr__(self, "object_center", center)
        if not (math.isfinite(self.wall_time) and self.wall_time >= 0.0):
            raise ValueError(f"wall_time must be finite and >= 0, got {self.wall_time}")

    @property
    def infeasible_reason(self) -> str | None:
        """Why the pose is infeasible (Q_c = 0), or ``None``: unreachable first, then collision."""
        if not self.reachable:
            return "no_ik"
        if self.workbench_collision:
            return "workbench_collision"
        return None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (inverse: :meth:`from_dict`)."""
        lift = self.lift
        return {
            "fingertips": [tip.to_dict() for tip in self.fingertips],
            "joint_angles": self.joint_angles.tolist(),
            "reachable": self.reachable,
            "workbench_collision": self.workbench_collision,
            "colliding_links": list(self.colliding_links),
            "failure": self.failure,
            "lift": None if lift is None else {
                "success": lift.success, "rise": lift.rise, "slip": lift.slip,
                "reason": lift.reason,
            },
            "object_center": None if self.object_center is None else self.object_center.tolist(),
            "wall_time": self.wall_time,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RobotReport:
        """Rebuild from :meth:`to_dict` output (missing keys take their defaults)."""
        lift = data.get("lift")
        return cls(
            fingertips=tuple(FingertipReading.from_dict(tip) for tip in data.get("fingertips", ())),
            joint_angles=data.get("joint_angles", ()),
            reachable=bool(data.get("reachable", True)),
            workbench_collision=bool(data.get("workbench_collision", False)),
            colliding_links=tuple(data.get("colliding_links", ())),
            failure=data.get("failure"),
            lift=None if lift is None else LiftResult(
                success=bool(lift["success"]), rise=float(lift["rise"]),
                slip=float(lift["slip"]), reason=lift.get("reason"),
            ),
            object_center=data.get("object_center"),
            wall_time=float(data.get("wall_time", 0.0)),
        )

