"""Experiment campaigns reproducing the paper's tables, their execution backends, and reports."""

from graspbo.experiments.campaign import (
    CampaignConflictError,
    CampaignReport,
    CampaignSpec,
    SerialBackend,
    plan,
    run_campaign,
)
from graspbo.experiments.local import LocalPoolBackend
from graspbo.experiments.presets import PRESETS, Cell, Preset, get_preset
from graspbo.experiments.seeding import optimization_seed, world_seed
from graspbo.experiments.tasks import Task, TaskResult, run_task

__all__ = [
    "PRESETS",
    "CampaignConflictError",
    "CampaignReport",
    "CampaignSpec",
    "Cell",
    "LocalPoolBackend",
    "Preset",
    "SerialBackend",
    "Task",
    "TaskResult",
    "get_preset",
    "optimization_seed",
    "plan",
    "run_campaign",
    "run_task",
    "world_seed",
]
