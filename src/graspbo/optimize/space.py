"""From a run's settings to its pose space and poses: one path for the loop and the service."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graspbo.objective import PoseSpace
from graspbo.outcome import GraspPose

#: Stiffness bounds of the ``pose+stiffness`` space, N·m/rad (CLASH's soft to stiff setting).
STIFFNESS_RANGE = (0.1, 1.0)
#: Height of the search box's floor above the support plane the object rests on, metres: the
#: palm's inner face no lower than this (the palm itself is 2 cm thick behind it).
TABLE_CLEARANCE = 0.01


def make_pose_space(space: str, lower: ArrayLike, upper: ArrayLike, center: ArrayLike,
                    finger_length: float) -> PoseSpace:
    """The pose space of a run: the paper's 4-D pose, or it plus the finger stiffness.

    The object rests on its support (the table), so the bottom of its bounding box is the
    support plane: the search box's floor is :data:`TABLE_CLEARANCE` above it.

    Parameters
    ----------
    space : {"pose", "pose+stiffness"}
        Which parameters are optimized.
    lower, upper : array_like, shape (3,)
        The object's bounding box, world frame, metres.
    center : array_like, shape (3,)
        The point the palm is aimed at.
    finger_length : float
        Length of the hand's fingers, metres.
    """
    floor = float(np.asarray(lower, dtype=float)[2]) + TABLE_CLEARANCE
    return PoseSpace(lower, upper, center, finger_length=finger_length,
                     stiffness_range=STIFFNESS_RANGE if space == "pose+stiffness" else None,
                     floor=floor)


def decode_pose(pose_space: PoseSpace, x: np.ndarray, stiffness: float | None) -> GraspPose:
    """The palm pose of ``x``, carrying the fixed ``stiffness`` when it is not optimized."""
    return _with_stiffness(pose_space.decode(x), stiffness)


def decode_poses(pose_space: PoseSpace, points: np.ndarray,
                 stiffness: float | None) -> list[GraspPose]:
    """The palm poses of the stack ``points (n, d)``, as :func:`decode_pose` gives each."""
    return [_with_stiffness(pose, stiffness) for pose in pose_space.decode_many(points)]


def _with_stiffness(pose: GraspPose, stiffness: float | None) -> GraspPose:
    if pose.stiffness is None and stiffness is not None:
        return GraspPose(pose.position, pose.orientation, stiffness=stiffness,
                         params=pose.params)
    return pose


__all__ = ["STIFFNESS_RANGE", "decode_pose", "decode_poses", "make_pose_space"]
