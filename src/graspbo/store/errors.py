"""Exceptions raised by the run store; every message says what to do about it."""

from __future__ import annotations


class StoreError(Exception):
    """The store file cannot be used (format, newer schema, unwritable) or a write was refused."""


class RunNotFoundError(StoreError, KeyError):
    """No run of the requested name is in the store."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class RunExistsError(StoreError):
    """A run of that name already exists (names are unique within a store)."""


class DuplicateTrialError(StoreError):
    """A trial with that index is already stored for the run; stored trials are immutable."""


class ChangeRefusedError(StoreError):
    """A deletion or rename the runs' state does not allow (a run still running, child runs,
    a campaign); the message says how to go ahead."""


class PendingNotFoundError(StoreError):
    """The run has no pending trial of the requested index (never handed out, or stored)."""
