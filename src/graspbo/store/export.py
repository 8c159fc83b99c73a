"""Flat exports of stored trials: CSV (one column per value) and JSON (nested, as stored)."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from graspbo.store.records import RunRecord, TrialRecord

RunTrials = Sequence[tuple[RunRecord, Sequence[TrialRecord]]]

#: The leading columns of every CSV row, before x, pose, components and timings.
BASE_COLUMNS = ("run", "index", "phase", "y", "failure", "created")


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    """Put every scalar of a nested dict/list under ``prefix_key_index`` style column names."""
    if isinstance(value, dict):
        for key, item in value.items():
            _flatten(f"{prefix}_{key}" if prefix else str(key), item, out)
    elif isinstance(value, list | tuple):
        for position, item in enumerate(value):
            _flatten(f"{prefix}_{position}", item, out)
    else:
        out[prefix] = value


def trial_row(run_name: str, trial: TrialRecord) -> dict[str, Any]:
    """One flat row: the base columns, ``x_<i>``, ``pose_*``, every component, ``time_*``.

    Components keep their own names as columns; a component whose name equals a base column
    is written as ``component_<name>``.
    """
    row: dict[str, Any] = {
        "run": run_name,
        "index": trial.index,
        "phase": trial.phase,
        "y": trial.y,
        "failure": trial.failure,
        "created": trial.created,
    }
    _flatten("x", list(trial.x), row)
    if trial.pose is not None:
        _flatten("pose", trial.pose, row)
    components: dict[str, Any] = {}
    _flatten("", trial.components, components)
    for name, value in components.items():
        row[f"component_{name}" if name in row else name] = value
    _flatten("time", trial.timings, row)
    return row


def trial_rows(selected: RunTrials) -> tuple[list[str], list[dict[str, Any]]]:
    """The flat rows of every trial of ``selected`` and the union of their columns, in order."""
    rows = [trial_row(run.name, trial) for run, trials in selected for trial in trials]
    columns = list(BASE_COLUMNS)
    seen = set(columns)
    for row in rows:
        for name in row:
            if name not in seen:
                seen.add(name)
                columns.append(name)
    return columns, rows


@contextmanager
def _text_output(destination: str | os.PathLike[str] | IO[str]) -> Iterator[IO[str]]:
    if isinstance(destination, str | os.PathLike):
        with Path(destination).open("w", newline="", encoding="utf-8") as handle:
            yield handle
    else:
        yield destination


def write_csv(selected: RunTrials, destination: str | os.PathLike[str] | IO[str]) -> int:
    """Write ``selected`` trials as CSV to a path or text stream; return the number of rows."""
    columns, rows = trial_rows(selected)
    with _text_output(destination) as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, restval="", lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return len(rows)


def write_json(selected: RunTrials, destination: str | os.PathLike[str] | IO[str]) -> int:
    """Write ``selected`` runs with their trials as one JSON document; return the trial count."""
    document = {
        "runs": [
            {**run.as_dict(), "trials": [trial.as_dict() for trial in trials]}
            for run, trials in selected
        ]
    }
    with _text_output(destination) as handle:
        json.dump(document, handle, indent=2, allow_nan=False)
        handle.write("\n")
    return sum(len(trials) for _, trials in selected)
