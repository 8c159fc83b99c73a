"""Plain records the run store reads and writes.

The store sits below every other layer, so these records hold JSON-ready values only (numbers,
strings, lists, dicts): the caller turns its poses and evaluations into dictionaries.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

from graspbo.store.owners import OwnerRecord, RunState, run_state

Phase = Literal["init", "bo"]
RunStatus = Literal["running", "finished", "failed"]

PHASES: tuple[str, ...] = ("init", "bo")
RUN_STATUSES: tuple[str, ...] = ("running", "finished", "failed")


def to_json(value: Any, what: str) -> str:
    """Serialize ``value`` as strict JSON (no NaN or infinity), naming ``what`` on failure."""
    try:
        return json.dumps(value, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{what} must be JSON-serializable with finite numbers: {error}") from None


@dataclass(frozen=True)
class TrialRecord:
    """One evaluated point of a run.

    Parameters
    ----------
    index : int
        Position of the trial in its run, ``>= 0``; unique within the run.
    phase : {"init", "bo"}
        Initial design point or a point proposed by the optimizer.
    x : sequence of float
        The optimized parameters in the search space's units.
    y : float
        The objective value told to the optimizer; finite.
    components : dict
        Every component of the evaluation (JSON values), e.g. ``Evaluation.as_dict()``.
    pose : dict or None
        The decoded pose (JSON values), for records and export.
    failure : str or None
        Why the evaluation ended early or was infeasible, if it did.
    timings : dict of str to float
        Seconds spent per stage (e.g. ``{"simulation": 1.2, "optimizer": 0.3}``).
    created : str or None
        UTC time the trial was stored (ISO 8601); set by the store, ignored on append.
    """

    index: int
    phase: Phase
    x: tuple[float, ...]
    y: float
    components: dict[str, Any] = field(default_factory=dict)
    pose: dict[str, Any] | None = None
    failure: str | None = None
    timings: dict[str, float] = field(default_factory=dict)
    created: str | None = None

    def __post_init__(self) -> None:
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise ValueError(f"trial index must be a non-negative integer, got {self.index!r}")
        if self.phase not in PHASES:
            raise ValueError(f"trial phase must be one of {PHASES}, got {self.phase!r}")
        x = tuple(float(v) for v in self.x)
        if not all(math.isfinite(v) for v in x):
            raise ValueError(f"trial x must be finite, got {list(x)}")
        object.__setattr__(self, "x", x)
        y = float(self.y)
        if not math.isfinite(y):
            raise ValueError(f"trial y must be finite, got {self.y!r}")
        object.__setattr__(self, "y", y)
        timings = {str(k): float(v) for k, v in self.timings.items()}
        object.__setattr__(self, "timings", timings)

    def as_dict(self) -> dict[str, Any]:
        """The record as a JSON-ready dictionary."""
        return {
            "index": self.index,
            "phase": self.phase,
            "x": list(self.x),
            "y": self.y,
            "components": dict(self.components),
            "pose": self.pose,
            "failure": self.failure,
            "timings": dict(self.timings),
            "created": self.created,
        }


def best_trial(trials: Iterable[TrialRecord]) -> TrialRecord:
    """The trial with the highest ``y``; of equal values, the one of the lowest index.

    Parameters
    ----------
    trials : iterable of TrialRecord
        The trials of one run, in any order.

    Raises
    ------
    ValueError
        ``trials`` is empty (a run has a best trial only once one is stored; check first).
    """
    best = max(trials, key=lambda t: (t.y, -t.index), default=None)
    if best is None:
        raise ValueError("there is no best trial of no trials; store a trial first")
    return best


@dataclass(frozen=True)
class PendingRecord:
    """A trial handed out to be evaluated and not stored yet (the HTTP service's ``ask``).

    Parameters
    ----------
    index : int
        The index its trial will have in its run, ``>= 0``.
    phase : {"init", "bo"}
        Initial design point or a point proposed by the optimizer.
    x : sequence of float
        The point in the search space's units; finite.
    pose : dict
        The decoded pose (JSON values).
    asked, issued : float
        Unix times of the first and of the latest hand-out.
    attempts : int
        How many times the trial was handed out, ``>= 1``.
    optimizer : float
        Seconds the optimizer took to propose it.
    """

    index: int
    phase: Phase
    x: tuple[float, ...]
    pose: dict[str, Any]
    asked: float
    issued: float
    attempts: int = 1
    optimizer: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise ValueError(f"pending index must be a non-negative integer, got {self.index!r}")
        if self.phase not in PHASES:
            raise ValueError(f"pending phase must be one of {PHASES}, got {self.phase!r}")
        x = tuple(float(v) for v in self.x)
        if not all(math.isfinite(v) for v in x):
            raise ValueError(f"pending x must be finite, got {list(x)}")
        object.__setattr__(self, "x", x)
        attempts = self.attempts
        if isinstance(attempts, bool) or not isinstance(attempts, int) or attempts < 1:
            raise ValueError(f"pending attempts must be a positive integer, got {attempts!r}")
        for name in ("asked", "issued", "optimizer"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"pending {name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)


@dataclass(frozen=True)
class RunRecord:
    """A run as stored: its identity, configuration and state.

    Parameters
    ----------
    name : str
        Unique name within the store.
    config : dict
        The run's configuration as given at creation (JSON values); immutable but for its
        budget (:meth:`graspbo.store.RunStore.update_run_config`).
    seed : int or None
        The run's random seed; immutable.
    status : {"running", "finished", "failed"}
        Current state.
    created, finished : str, str or None
        UTC times (ISO 8601) of creation and of the end of the run.
    code_version : str
        Version of graspbo that created the run.
    n_trials : int
        Number of trials stored for the run when the record was read.
    owner : OwnerRecord or None
        The process that works or worked on it (:mod:`graspbo.store.owners`), if one claimed it.
    """

    name: str
    config: dict[str, Any]
    seed: int | None
    status: RunStatus
    created: str
    finished: str | None
    code_version: str
    n_trials: int = 0
    owner: OwnerRecord | None = None

    @property
    def state(self) -> RunState:
        """What the run is doing now: its status, or for a running run whether its process
        still works on it (:func:`graspbo.store.owners.run_state`)."""
        return run_state(self.status, self.owner)

    def as_dict(self) -> dict[str, Any]:
        """The record as a JSON-ready dictionary, with its :attr:`state` (``state``,
        ``state_text``)."""
        state = self.state
        return {
            "name": self.name,
            "config": dict(self.config),
            "seed": self.seed,
            "status": self.status,
            "created": self.created,
            "finished": self.finished,
            "code_version": self.code_version,
            "n_trials": self.n_trials,
            "state": state.label,
            "state_text": state.text,
        }


@dataclass(frozen=True)
class SessionRecord:
    """One invocation of the work a run stands for (a ``graspbo campaign`` call of a campaign):
    bookkeeping of where and how long it ran, not an evaluated point.

    Parameters
    ----------
    started : str
        UTC time the invocation started (ISO 8601).
    wall_time : float
        Seconds it took, ``>= 0``.
    backend : str
        Where its work ran (e.g. ``"2 local processes"``).
    machine : dict
        The machine it ran on (JSON values: CPU, cores, load, platform).
    code : str or None
        Revision of the code that ran, if known.
    details : dict
        Anything else worth keeping (JSON values), e.g. the tasks it ran and skipped.
    created : str or None
        UTC time the session was stored (ISO 8601); set by the store, ignored on add.
    """

    started: str
    wall_time: float
    backend: str
    machine: dict[str, Any] = field(default_factory=dict)
    code: str | None = None
    details: dict[str, Any] = field(default_factory=dict)
    created: str | None = None

    def __post_init__(self) -> None:
        wall_time = float(self.wall_time)
        if not (math.isfinite(wall_time) and wall_time >= 0.0):
            raise ValueError(f"session wall_time must be finite and >= 0, got {self.wall_time!r}")
        object.__setattr__(self, "wall_time", wall_time)
        for name in ("started", "backend"):
            if not isinstance(getattr(self, name), str):
                raise ValueError(f"session {name} must be a string, got {getattr(self, name)!r}")
