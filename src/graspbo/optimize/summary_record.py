"""The run summary's shape: what ``summary.json`` holds, the table prints and readers read.

:func:`graspbo.optimize.summarize` builds a :class:`RunSummary` and writes it as JSON; the
command-line table (:func:`graspbo.cli.run_summary.summary_table`) reads its fields, so a field
renamed or dropped here is a type error there, not a ``KeyError`` at the end of a run.
"""

from __future__ import annotations

from typing import Any, NotRequired, TypedDict


class PoseRecord(TypedDict):
    """A pose as an answer gives it: position and quaternion (x, y, z, w), world frame, and
    the optimized parameters by name."""

    position: list[float] | None
    quaternion: list[float] | None
    params: dict[str, float]


class BestRecord(TypedDict):
    """The trial of the highest y."""

    trial: int
    y: float
    phase: str


class AnswerRecord(TypedDict):
    """A run's answer (:meth:`graspbo.optimize.answer.RunAnswer.as_dict`)."""

    source: str
    trial: int
    phase: str
    y: float
    pose: PoseRecord
    lifts: int | None
    attempts: int | None
    lift_rate_interval: list[float] | None
    perturbation: str | None
    note: str | None
    test: str | None
    other_engine: str | None
    other_lifts: int | None
    other_attempts: int | None
    other_lift_rate_interval: list[float] | None
    colliding_links: int | None
    reached: int | None
    reach_draws: int | None
    best_y: BestRecord


class LiftRecord(TypedDict):
    """The lift test of the answer."""

    trial: int
    success: bool
    rise_m: float
    slip_m: float
    reason: str | None


class RunSummary(TypedDict):
    """Everything ``graspbo optimize`` reports of a finished run (``summary.json``)."""

    run: str
    store: str
    object: str
    object_source: str | None
    mode: str
    objective: str
    strategy: str
    weights: list[float]
    seed: int
    world: dict[str, Any]
    best_y: float
    best_trial: int
    best_phase: str
    best_components: dict[str, Any]
    best_pose: dict[str, Any] | None
    lift_success: bool | None
    lift: LiftRecord | None
    answer: AnswerRecord
    answer_trial: int
    answer_y: float
    answer_pose: dict[str, Any] | None
    answer_components: dict[str, Any]
    robustness: dict[str, Any] | None
    cross_check: dict[str, Any] | None
    extended_trials: int
    first_check: str | None
    n_trials: int
    executions: dict[str, int | None]
    infeasible_trials: dict[str, int]
    resumed_trials: int
    replayed_trials: int | None
    first_trial_above_0_5: int | None
    simulation_time_s: float
    optimizer_time_s: float
    optimizer_phases_s: dict[str, float]
    check_time_s: float
    optimizer_to_simulation: float | None
    lift_time_s: float
    cross_check_time_s: float
    wall_time_s: float
    files: dict[str, str]
    command_wall_time_s: NotRequired[float]


__all__ = ["AnswerRecord", "BestRecord", "LiftRecord", "PoseRecord", "RunSummary"]
