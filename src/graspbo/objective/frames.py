"""Palm poses in the world frame and in the object frame, and as JSON-ready records.

The object frame is the object's body frame, given by its world position ``t`` and orientation
``q_o``. A world pose ``(p, q)`` is ``(R_o^T (p - t), q_o^-1 q)`` in it; a grasp moved rigidly
with its object keeps its object-frame pose.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray
from graspbo.outcome import GraspPose
from graspbo.transforms import (
    canonical_quaternion,
    quaternion_conjugate,
    quaternion_multiply,
    quaternion_rotate,
)


def _frame(position: ArrayLike, orientation: ArrayLike) -> tuple[FloatArray, FloatArray]:
    t = np.array(position, dtype=float).reshape(-1)
    q = np.array(orientation, dtype=float).reshape(-1)
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise ValueError(f"frame position must be a finite 3-vector, got {position!r}")
    norm = float(np.linalg.norm(q)) if q.shape == (4,) else 0.0
    if not (np.isfinite(norm) and norm > 1e-9):
        raise ValueError(f"frame orientation must be a non-zero quaternion (x, y, z, w), got {q}")
    return t, q / norm


def pose_in_frame(
    pose: GraspPose, frame_position: ArrayLike, frame_orientation: ArrayLike
) -> GraspPose:
    """``pose`` (world frame) expressed in the frame at ``frame_position, frame_orientation``.

    Parameters
    ----------
    pose : GraspPose
        A palm pose in the world frame.
    frame_position : array_like, shape (3,)
        Origin of the frame (e.g. the object pose), world frame, metres.
    frame_orientation : array_like, shape (4,)
        Orientation of the frame, quaternion ``(x, y, z, w)``.

    Returns
    -------
    GraspPose
        The same palm pose in that frame; stiffness and params are kept.
    """
    t, q_frame = _frame(frame_position, frame_orientation)
    inverse = quaternion_conjugate(q_frame)
    return GraspPose(
        position=quaternion_rotate(inverse, pose.position - t),
        orientation=canonical_quaternion(quaternion_multiply(inverse, pose.orientation)),
        stiffness=pose.stiffness,
        params=dict(pose.params),
    )


def pose_from_frame(
    local_pose: GraspPose, frame_position: ArrayLike, frame_orientation: ArrayLike
) -> GraspPose:
    """Inverse of :func:`pose_in_frame`: a pose given in the frame, returned in the world frame."""
    t, q_frame = _frame(frame_position, frame_orientation)
    return GraspPose(
        position=t + quaternion_rotate(q_frame, local_pose.position),
        orientation=canonical_quaternion(quaternion_multiply(q_frame, local_pose.orientation)),
        stiffness=local_pose.stiffness,
        params=dict(local_pose.params),
    )


def pose_to_dict(pose: GraspPose) -> dict[str, Any]:
    """JSON-ready record of ``pose`` (inverse: :func:`pose_from_dict`)."""
    return {
        "position": pose.position.tolist(),
        "orientation": pose.orientation.tolist(),
        "stiffness": pose.stiffness,
        "params": dict(pose.params),
    }


def pose_from_dict(data: dict[str, Any]) -> GraspPose:
    """Rebuild a pose from :func:`pose_to_dict` output."""
    return GraspPose(
        position=data["position"],
        orientation=data["orientation"],
        stiffness=data.get("stiffness"),
        params=dict(data.get("params", {})),
    )
