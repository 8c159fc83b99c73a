"""The settings of one study (an optimization driven over HTTP), stored with its run as JSON."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from graspbo.grasp import QualityWeights
from graspbo.grasp.normalization import MetricReferences, box_references
from graspbo.objective import DEFAULT_ALPHA, EvaluationFunction, PoseSpace
from graspbo.optimize.config import (
    OBJECTIVES,
    ObjectiveKind,
    OptimizerKind,
    SpaceKind,
    check_stiffness,
)
from graspbo.optimize.parts import ScoringSpec, SearchSpec
from graspbo.optimize.space import decode_pose, make_pose_space
from graspbo.outcome import GraspPose
from graspbo.robot.adapter import DEFAULT_FINGER_LENGTH, box_radius
from graspbo.robot.taxels import TaxelLayout

#: The run config's ``kind`` of a study (``graspbo optimize`` writes ``"optimize"``).
STUDY_KIND = "study"

#: Q_m weights of the paper's optimization on the real robot: each metric's share of the
#: successful lifts in its simulation-vs-robot test (8, 9, 5 and 9 of 31, Table V).
REAL_ROBOT_WEIGHTS = (8 / 31, 9 / 31, 5 / 31, 9 / 31)

#: Seconds after which a trial that was asked and never told is handed out again.
DEFAULT_PENDING_TIMEOUT = 600.0


def _vector(value: Any, size: int, name: str) -> tuple[float, ...]:
    array = np.array(value, dtype=float).reshape(-1)
    if array.shape != (size,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be {size} finite numbers, got {value!r}")
    return tuple(float(v) for v in array)


def _choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")


@dataclass(frozen=True)
class StudyConfig:
    """Everything that determines a study: the object, the hand, the objective and the budget.

    The defaults are the paper's optimization on the real robot: 5 initial and 25 BO trials,
    ``y_gr`` with the weights :data:`REAL_ROBOT_WEIGHTS`, tactile contacts.

    Parameters
    ----------
    bounds_lower, bounds_upper : sequence of 3 floats
        The object's axis-aligned bounding box, world frame, metres.
    center : sequence of 3 floats
        The point the palm is aimed at (the object centre), world frame.
    object : str or None
        The object's catalogue name, when the study was created from one (for records).
    object_position, object_orientation : sequences of 3 and 4 floats
        The object frame in which poses are also reported; default the centre, unrotated.
    torque_scale : float or None
        The object's radius for the wrench metrics, metres; default the distance from the centre
        to the farthest corner of the box.
    objective : {"gr", "ar", "cp", "simple"}
        The evaluation function.
    weights : 4 or 5 floats
        Q_m weights (iso, eps, vol, uni, and sup when given).
    alpha : float
        Weight of the heuristic terms AR and CR.
    n_init, iterations : int
        Initial design size and optimizer trials after it.
    seed : int
        The optimizer's seed.
    optimizer, hyperparameters, space : str
        As in :class:`graspbo.optimize.OptimizeConfig`.
    stiffness : float or None
        Fixed finger stiffness sent with every pose (space ``"pose"``), N·m/rad.
    finger_length : float
        Finger length of the hand (the search box enlargement), metres.
    n_fingers : int
        Fingers of the hand, each with one tactile patch.
    layout : TaxelLayout
        The fingertip patches.
    pending_timeout : float
        Seconds after which an unanswered trial is handed out again.
    max_pending : int
        Trials handed out and not told at one time (default 1: one robot, one trial at a time;
        more for several robots or simulators sharing the study).
    references : MetricReferences or None
        Metric references (:mod:`graspbo.grasp.normalization`); ``None``: computed from the
        bounding box.
    """

    bounds_lower: tuple[float, ...]
    bounds_upper: tuple[float, ...]
    center: tuple[float, ...]
    object: str | None = None
    object_position: tuple[float, ...] | None = None
    object_orientation: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    torque_scale: float | None = None
    objective: ObjectiveKind = "gr"
    weights: tuple[float, ...] = REAL_ROBOT_WEIGHTS
    alpha: float = DEFAULT_ALPHA
    n_init: int = 5
    iterations: int = 25
    seed: int = 0
    optimizer: OptimizerKind = "bo"
    hyperparameters: str = "mcmc"
    space: SpaceKind = "pose"
    stiffness: float | None = None
    finger_length: float = DEFAULT_FINGER_LENGTH
    n_fingers: int = 3
    layout: TaxelLayout = field(default_factory=TaxelLayout)
    pending_timeout: float = DEFAULT_PENDING_TIMEOUT
    max_pending: int = 1
    references: MetricReferences | None = None

    def __post_init__(self) -> None:
        lower = _vector(self.bounds_lower, 3, "bounds_lower")
        upper = _vector(self.bounds_upper, 3, "bounds_upper")
        center = _vector(self.center, 3, "center")
        object.__setattr__(self, "bounds_lower", lower)
        object.__setattr__(self, "bounds_upper", upper)
        object.__setattr__(self, "center", center)
        position = center if self.object_position is None else self.object_position
        object.__setattr__(self, "object_position", _vector(position, 3, "object_position"))
        orientation = _vector(self.object_orientation, 4, "object_orientation")
        if not math.isclose(float(np.linalg.norm(orientation)), 1.0, abs_tol=1e-6):
            raise ValueError(f"object_orientation must be a unit quaternion, got {orientation}")
        object.__setattr__(self, "object_orientation", orientation)
        scale = box_radius(lower, upper, center) if self.torque_scale is None else self.torque_scale
        if not (math.isfinite(scale) and scale > 0.0):
            raise ValueError(f"torque_scale must be positive, got {scale}")
        object.__setattr__(self, "torque_scale", float(scale))
        if not (math.isfinite(self.alpha) and self.alpha >= 0.0):
            raise ValueError(f"alpha must be finite and >= 0, got {self.alpha}")
        if isinstance(self.n_fingers, bool) or not 1 <= int(self.n_fingers) <= 16:
            raise ValueError(f"n_fingers must be an integer in [1, 16], got {self.n_fingers}")
        if not (math.isfinite(self.pending_timeout) and self.pending_timeout > 0.0):
            raise ValueError(f"pending_timeout must be positive, got {self.pending_timeout}")
        if isinstance(self.max_pending, bool) or not isinstance(self.max_pending, int) \
                or self.max_pending < 1:
            raise ValueError(f"max_pending must be an integer >= 1, got {self.max_pending!r}")
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        QualityWeights.of(self.weights)  # a study names its weights: no strategy default
        _choice("objective", self.objective, OBJECTIVES)
        _ = self.search  # its part checks the budget, the seed and the search choices
        check_stiffness(self.stiffness)
        self.pose_space()  # box, centre inside it, finger length

    @property
    def frame_position(self) -> tuple[float, ...]:
        """:attr:`object_position`, which construction always fills in (default the centre)."""
        if self.object_position is None:
            raise AssertionError("StudyConfig.__post_init__ sets object_position")
        return self.object_position

    @property
    def object_radius(self) -> float:
        """:attr:`torque_scale`, which construction always fills in (default the box radius)."""
        if self.torque_scale is None:
            raise AssertionError("StudyConfig.__post_init__ sets torque_scale")
        return self.torque_scale

    @property
    def n_trials(self) -> int:
        """Total number of trials of the study."""
        return self.n_init + self.iterations

    @property
    def search(self) -> SearchSpec:
        """How the study searches: the paper's plain BO (a robot's study is not gated by a
        simulated check), with its budget and seed."""
        return SearchSpec("paper", self.optimizer, self.hyperparameters, self.space,
                          self.n_init, self.iterations, self.seed)

    @property
    def scoring(self) -> ScoringSpec:
        """How the study scores the robot's grasps."""
        return ScoringSpec(self.objective, QualityWeights.of(self.weights), alpha=self.alpha)

    def pose_space(self) -> PoseSpace:
        """The optimized parameters and their decoding."""
        return make_pose_space(self.space, self.bounds_lower, self.bounds_upper, self.center,
                               self.finger_length)

    def decode(self, pose_space: PoseSpace, x: np.ndarray) -> GraspPose:
        """The pose of ``x``, carrying the fixed stiffness when it is not optimized."""
        return decode_pose(pose_space, x, self.stiffness)

    def evaluation(self) -> EvaluationFunction:
        """The study's evaluation function."""
        scoring = self.scoring
        references = self.references or box_references(
            self.bounds_lower, self.bounds_upper, self.center, torque_scale=self.object_radius,
            mu=scoring.friction, edges=scoring.cone_edges)
        return scoring.evaluation(references)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (inverse: :meth:`from_dict`)."""
        data = asdict(self)
        data["layout"] = self.layout.to_dict()
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> StudyConfig:
        """Rebuild from :meth:`to_dict` output."""
        data = {k: v for k, v in data.items() if k != "kind"}
        data["layout"] = TaxelLayout.from_dict(data["layout"])
        if data.get("references") is not None:
            data["references"] = MetricReferences.from_dict(data["references"])
        return cls(**data)
