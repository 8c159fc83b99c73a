"""A campaign's budget on resume: the same, more repetitions per cell when asked, or refused."""

from __future__ import annotations

from typing import Any

from graspbo.optimize.config import settings_differences
from graspbo.store import RunReader

#: The keys of a campaign's record that are its budget, decided apart from its settings.
BUDGET_KEYS = ("reps", "iterations")


def budget_refusal(where: str, stored: dict[str, Any], given: dict[str, Any], *,
                   extend: bool) -> str | None:
    """Why the campaign ``where`` (``"campaign 'x' in runs.db"``), recorded as ``stored``,
    cannot continue to the budget of the record ``given``, or None when it can (the same
    budget, or more repetitions per cell with ``extend``).

    Its optimizations' BO trials are never changed (their lift tests and robustness checks are
    of the answers of that budget), nor are repetitions taken away (they are stored).
    """
    if stored.get("iterations") != given["iterations"]:
        difference = settings_differences({"iterations": stored.get("iterations")},
                                          {"iterations": given["iterations"]})
        return (f"{where} was started with another budget: {difference}; the BO trials of a "
                "campaign's optimizations are not extended (those finished, and their lift "
                f"tests, are of that budget): give --iterations {stored.get('iterations')} to "
                "continue it, or another --name for a new campaign")
    had, asked = stored["reps"], given["reps"]
    if asked == had:
        return None
    if asked < had:
        return (f"{where} has {had} repetitions per cell, more than --reps {asked}; a budget "
                f"is not reduced, even with --extend-budget: give --reps {had} to continue it")
    difference = settings_differences({"reps": had}, {"reps": asked})
    if not extend:
        return (f"{where} was started with another budget: {difference}; give "
                f"--extend-budget to store the new budget ({asked} repetitions per cell), or "
                f"--reps {had} to continue it as it is")
    return None


def stored_reps(store: RunReader, name: str, record: dict[str, Any]) -> int | None:
    """The repetitions per cell of the campaign ``name``: its record's, or for a record made
    before graspbo stored them, the most any of its sessions ran (None without a session)."""
    if "reps" in record:
        return int(record["reps"])
    ran = [s.details.get("reps") for s in store.sessions(name)]
    return max((int(r) for r in ran if isinstance(r, int)), default=None)


__all__ = ["BUDGET_KEYS", "budget_refusal", "stored_reps"]
