"""Request and response bodies of the HTTP API (pydantic), validated before anything is written.

Every number must be finite (``NaN`` and infinities are refused with the field's name), unknown
fields are refused, and every list has a length bound so no request can ask for unbounded work.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from graspbo.outcome import FAILURE_REASONS
from graspbo.service.config import (
    DEFAULT_FINGER_LENGTH,
    DEFAULT_PENDING_TIMEOUT,
    REAL_ROBOT_WEIGHTS,
)
from graspbo.store.names import NAME_PATTERN

#: Largest magnitude of a ready ``y``: every evaluation function of graspbo stays within
#: ``1 + 2 alpha`` (normalized metrics in [0, 1], ``alpha <= 100``), so more is a client's error.
Y_LIMIT = 1000.0

Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Quaternion = Annotated[list[float], Field(min_length=4, max_length=4)]
Axes = Annotated[list[float], Field(min_length=3, max_length=3)]
TaxelRow = Annotated[list[Axes], Field(min_length=1, max_length=64)]
TaxelGrid = Annotated[list[TaxelRow], Field(min_length=1, max_length=64)]
JacobianRow = Annotated[list[float], Field(max_length=64)]
NonNegative = Annotated[float, Field(ge=0.0)]


class Strict(BaseModel):
    """Base of every body: no unknown fields, no NaN or infinity."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


# -- study creation --------------------------------------------------------------------------


class Box(Strict):
    """An axis-aligned box, world frame, metres."""

    lower: Vector3
    upper: Vector3


class Frame(Strict):
    """A frame's origin and orientation (quaternion x, y, z, w), world frame."""

    position: Vector3
    orientation: Quaternion = [0.0, 0.0, 0.0, 1.0]


class TaxelLayoutBody(Strict):
    """One fingertip patch: grid, taxel pitch (m) and contact threshold (N)."""

    rows: int = Field(default=4, ge=1, le=64)
    cols: int = Field(default=4, ge=1, le=64)
    pitch: float = Field(default=0.006, gt=0.0, le=0.1)
    threshold: float = Field(default=0.05, ge=0.0, le=100.0)


class HandBody(Strict):
    """The hand: finger count and length, fixed stiffness, fingertip patches."""

    n_fingers: int = Field(default=3, ge=1, le=16)
    finger_length: float = Field(default=DEFAULT_FINGER_LENGTH, gt=0.0, le=1.0)
    stiffness: float | None = Field(default=None, gt=0.0, le=1000.0)
    taxels: TaxelLayoutBody = TaxelLayoutBody()


class ReferencesBody(Strict):
    """Raw metric values that normalize to 1 (e.g. from the object's mesh); see
    :mod:`graspbo.grasp.normalization`."""

    iso: float = Field(gt=0.0, le=1e6)
    eps: float = Field(gt=0.0, le=1e6)
    vol: float = Field(gt=0.0, le=1e6)
    uni: float = Field(gt=0.0, le=1e6)
    sup: float = Field(default=1.0, gt=0.0, le=1e6)


class StudyCreate(Strict):
    """A new study: the object (a catalogue name, or its box and centre), hand, objective, budget.

    The defaults are the paper's optimization on the real robot (5 + 25 trials, ``y_gr``, the
    weights of its Table V successes).
    """

    name: str = Field(pattern=NAME_PATTERN)
    object: str | None = Field(default=None, max_length=64, description="catalogue object name")
    bounds: Box | None = None
    center: Vector3 | None = None
    object_frame: Frame | None = None
    torque_scale: float | None = Field(default=None, gt=0.0, le=10.0)
    hand: HandBody = HandBody()
    objective: Literal["gr", "ar", "cp", "simple"] = "gr"
    weights: Annotated[list[NonNegative], Field(min_length=4, max_length=5)] = list(
        REAL_ROBOT_WEIGHTS
    )
    alpha: float = Field(default=0.1, ge=0.0, le=100.0)
    n_init: int = Field(default=5, ge=1, le=1000)
    iterations: int = Field(default=25, ge=0, le=10000)
    seed: int = Field(default=0, ge=0, le=2**32 - 1)
    optimizer: Literal["bo", "random", "sobol"] = "bo"
    hyperparameters: Literal["mcmc", "map", "ml2"] = "mcmc"
    space: Literal["pose", "pose+stiffness"] = "pose"
    pending_timeout: float = Field(default=DEFAULT_PENDING_TIMEOUT, gt=0.0, le=7 * 86400.0)
    max_pending: int = Field(default=1, ge=1, le=64,
                             description="trials handed out and not told at one time")
    references: ReferencesBody | None = Field(
        default=None, description="metric references; default: from the bounding box")
    extend_budget: bool = Field(
        default=False, description="an existing study given another iterations: store the new "
        "budget and continue to it (refused otherwise, and below the trials told)")

    @model_validator(mode="after")
    def _one_object(self) -> StudyCreate:
        has_box = self.bounds is not None or self.center is not None
        if self.object is None and not (self.bounds is not None and self.center is not None):
            raise ValueError("give an object name, or both bounds and center")
        if self.object is not None and has_box:
            raise ValueError("give either an object name or bounds and center, not both")
        return self


# -- tell --------------------------------------------------------------------------------------


class LiftBody(Strict):
    """Result of a lift test."""

    success: bool
    rise: float = Field(ge=-10.0, le=10.0)
    slip: float = Field(ge=0.0, le=10.0)
    reason: str | None = Field(default=None, max_length=64)


class FingertipBody(Strict):
    """One fingertip patch: tared readings (rows x cols x 3, N) and its frame, world frame."""

    taxels: TaxelGrid
    position: Vector3
    orientation: Quaternion
    jacobian: Annotated[list[JacobianRow], Field(min_length=6, max_length=6)] | None = None


class ReportBody(Strict):
    """What the robot measured while executing the trial's pose."""

    fingertips: Annotated[list[FingertipBody], Field(max_length=16)] = []
    joint_angles: Annotated[list[float], Field(max_length=64)] = []
    reachable: bool = True
    workbench_collision: bool = False
    colliding_links: Annotated[list[Annotated[str, Field(max_length=64)]],
                               Field(max_length=64)] = []
    # Literal of a tuple is its members at run time (pydantic checks them); mypy needs a literal.
    failure: Literal[FAILURE_REASONS] | None = None  # type: ignore[valid-type]
    lift: LiftBody | None = None
    object_center: Vector3 | None = None
    wall_time: NonNegative = 0.0


class TellRequest(Strict):
    """The result of a trial: its id (or a point of your own) and a report or a ready y."""

    trial: int | None = Field(default=None, ge=0, le=1_000_000)
    x: Annotated[list[float], Field(min_length=1, max_length=16)] | None = None
    report: ReportBody | None = None
    y: float | None = Field(default=None, ge=-Y_LIMIT, le=Y_LIMIT)
    seconds: NonNegative | None = None

    @field_validator("trial", "y", "seconds", mode="before")
    @classmethod
    def _numbers_only(cls, value: Any) -> Any:
        """Refuse ``true``/``false`` and strings where a number is expected (no coercion)."""
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise ValueError("must be a number")
        return value

    @model_validator(mode="after")
    def _one_each(self) -> TellRequest:
        if (self.report is None) == (self.y is None):
            raise ValueError("give exactly one of report and y")
        if (self.trial is None) == (self.x is None):
            raise ValueError("give exactly one of trial and x")
        return self


# -- responses ---------------------------------------------------------------------------------


class PoseBody(BaseModel):
    """A palm pose: position (m), quaternion (x, y, z, w), optional stiffness (N·m/rad)."""

    position: list[float]
    orientation: list[float]
    stiffness: float | None = None


class Poses(BaseModel):
    """The same palm pose in the world frame and in the object frame."""

    world: PoseBody
    object: PoseBody


class AskResponse(BaseModel):
    """A trial to execute."""

    study: str
    trial: int
    phase: Literal["init", "bo"]
    x: list[float]
    params: dict[str, float]
    pose: Poses
    reissued: bool
    attempts: int
    n_told: int
    n_trials: int


class TrialView(BaseModel):
    """A told trial."""

    trial: int
    phase: Literal["init", "bo"]
    x: list[float]
    params: dict[str, float]
    pose: Poses
    y: float
    components: dict[str, Any]
    failure: str | None
    timings: dict[str, float]
    created: str | None


class TellResponse(BaseModel):
    """The stored result and the study's progress."""

    study: str
    trial: int
    y: float
    components: dict[str, Any]
    n_told: int
    n_trials: int
    complete: bool
    best: TrialView


class PendingView(BaseModel):
    """A trial handed out and not told yet."""

    trial: int
    phase: Literal["init", "bo"]
    attempts: int
    issued_at: float
    reissue_in: float


class AnswerPose(BaseModel):
    """The answer's palm pose, world frame: position (m), quaternion (x, y, z, w) and the
    optimized parameters by name."""

    position: list[float]
    quaternion: list[float]
    params: dict[str, float]


class BestY(BaseModel):
    """The trial of the highest y."""

    trial: int
    y: float
    phase: Literal["init", "bo"]


class AnswerView(BaseModel):
    """The grasp to execute and how it was chosen (:class:`graspbo.optimize.answer.RunAnswer`):
    a study's is its best-y trial (``source`` ``"best_y"``), with the robot's lift test of it
    as ``lifts`` of ``attempts`` when one was told."""

    source: Literal["robustness_check", "best_y"]
    trial: int
    phase: Literal["init", "bo"]
    y: float
    pose: AnswerPose
    lifts: int | None
    attempts: int | None
    lift_rate_interval: list[float] | None
    perturbation: str | None
    note: str | None = None
    best_y: BestY


class StudyStatus(BaseModel):
    """A study's answer, progress, pending trials, best trial and settings."""

    answer: AnswerView | None
    name: str
    status: Literal["running", "finished", "failed"]
    n_told: int
    n_trials: int
    complete: bool
    pending: list[PendingView]
    best: TrialView | None
    config: dict[str, Any]


class StudyList(BaseModel):
    """Names of the store's studies."""

    studies: list[str]


class TrialList(BaseModel):
    """Every told trial of a study."""

    trials: list[TrialView]


class Health(BaseModel):
    """Liveness of the server."""

    status: Literal["ok"]
    version: str
