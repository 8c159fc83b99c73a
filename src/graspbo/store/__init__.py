"""Crash-safe storage of optimization runs, their trials, pending trials and sessions in one
SQLite file.

See :class:`RunStore` for the storage contract; readers that never write type against
:class:`RunReader`, which both :class:`RunStore` and :class:`ReadOnlyRunStore` are.
"""

from graspbo.store.connection import DEFAULT_BUSY_TIMEOUT
from graspbo.store.errors import (
    ChangeRefusedError,
    DuplicateTrialError,
    PendingNotFoundError,
    RunExistsError,
    RunNotFoundError,
    StoreError,
)
from graspbo.store.owners import OwnerRecord, RunState, run_state
from graspbo.store.reader import RunReader
from graspbo.store.readonly import ReadOnlyRunStore
from graspbo.store.records import (
    PHASES,
    RUN_STATUSES,
    PendingRecord,
    RunRecord,
    SessionRecord,
    TrialRecord,
    best_trial,
)
from graspbo.store.run_store import RunStore
from graspbo.store.schema import SCHEMA_VERSION

__all__ = [
    "DEFAULT_BUSY_TIMEOUT",
    "PHASES",
    "RUN_STATUSES",
    "SCHEMA_VERSION",
    "ChangeRefusedError",
    "DuplicateTrialError",
    "OwnerRecord",
    "PendingNotFoundError",
    "PendingRecord",
    "ReadOnlyRunStore",
    "RunExistsError",
    "RunNotFoundError",
    "RunReader",
    "RunRecord",
    "RunState",
    "RunStore",
    "SessionRecord",
    "StoreError",
    "TrialRecord",
    "best_trial",
    "run_state",
]
