"""What is optimized and how it is scored: the grasp pose space and the evaluation functions."""

from graspbo.objective.evaluation import (
    DEFAULT_ALPHA,
    EVALUATION_KINDS,
    GOOD_GRASP,
    Evaluation,
    EvaluationFunction,
    make_evaluation,
    records_force_closure,
)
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
    "DEFAULT_ALPHA",
    "EVALUATION_KINDS",
    "GOOD_GRASP",
    "POSE_PARAMETERS",
    "SPACE_KINDS",
    "Evaluation",
    "EvaluationFunction",
    "PoseSpace",
    "aim_angles",
    "aim_orientation",
    "make_evaluation",
    "pose_from_dict",
    "pose_from_frame",
    "pose_in_frame",
    "pose_to_dict",
    "records_force_closure",
]
