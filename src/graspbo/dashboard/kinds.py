"""What kind of run a stored record is, and what it belongs to: a campaign, a parent run.

A run's config names its ``kind``: ``"optimize"`` (``graspbo optimize`` or a campaign's
optimization), ``"study"`` (``graspbo serve``), ``"campaign"``, ``"robustness"`` (the check of
the run ``<parent>/robustness``). A campaign's runs are named ``<campaign>/...``.
"""

from __future__ import annotations

from collections.abc import Iterable

from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunNotFoundError, RunReader, RunRecord

#: Run config ``kind`` of a campaign; its runs are named ``<campaign>/...``.
CAMPAIGN_KIND = "campaign"


def run_kind(run: RunRecord) -> str:
    """The ``kind`` of the run's config (``"optimize"``, ``"study"``, ``"campaign"``, ...)."""
    kind = run.config.get("kind")
    return kind if isinstance(kind, str) else "run"


def check_parent(run: RunRecord) -> str | None:
    """The run whose robustness check ``run`` is (``<parent>/robustness``), else ``None``."""
    suffix = "/" + ROBUSTNESS_RUN
    if run_kind(run) == ROBUSTNESS_RUN and run.name.endswith(suffix):
        return run.name[: -len(suffix)]
    return None


def campaign_of(name: str, campaigns: Iterable[str]) -> str | None:
    """The campaign among ``campaigns`` that the run ``name`` belongs to, else ``None``."""
    return next((c for c in campaigns if name.startswith(c + "/")), None)


def stored_campaign(store: RunReader, name: str) -> str | None:
    """The campaign of ``store`` that the run ``name`` belongs to, else ``None``: the
    shortest ``/``-prefix of the name that is a stored run of kind campaign."""
    parts = name.split("/")
    for end in range(1, len(parts)):
        prefix = "/".join(parts[:end])
        try:
            if run_kind(store.get_run(prefix)) == CAMPAIGN_KIND:
                return prefix
        except RunNotFoundError:
            continue
    return None


def campaign_runs(store: RunReader, campaign: str) -> list[str]:
    """The optimizations of the campaign ``campaign`` (its runs of kind ``optimize``)."""
    return [run.name for run in store.list_runs()
            if run.name.startswith(campaign + "/") and run_kind(run) == "optimize"]


def check_of(store: RunReader, name: str) -> RunRecord | None:
    """The robustness check of the run ``name`` (its child run), when it has one."""
    try:
        return store.get_run(f"{name}/{ROBUSTNESS_RUN}")
    except RunNotFoundError:
        return None


__all__ = ["CAMPAIGN_KIND", "campaign_of", "campaign_runs", "check_of", "check_parent",
           "run_kind", "stored_campaign"]
