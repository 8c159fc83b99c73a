"""What is optimized and how it is scored: the grasp pose space and the evaluation functions."""

from graspbo.objective.frames import pose_from_dict, pose_from_frame, pose_in_frame, pose_to_dict
from graspbo.objective.pose_space import (
    AIM_TOLERANCE,
    POSE_PARAMETERS,
    SPACE_KINDS,
    PoseSpace,
    aim_angles,
    aim_orientation,
)

__all__ = [
    "AIM_TOLERANCE",
    "POSE_PARAMETERS",
    "SPACE_KINDS",
    "PoseSpace",
    "aim_angles",
    "aim_orientation",
    "pose_from_dict",
    "pose_from_frame",
    "pose_in_frame",
    "pose_to_dict",
]
