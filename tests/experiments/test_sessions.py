"""A campaign's invocations are sessions, not runs with a trial: run lists and exports hold
trials only, and the report still reads each invocation's wall time, machine and backend."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.experiments import CampaignSpec, run_campaign
from graspbo.experiments.report import campaign_section
from graspbo.experiments.results import load_campaign
from graspbo.experiments.tasks import RunPayload, Task, TaskResult
from graspbo.store import ReadOnlyRunStore


class NothingBackend:
    """A backend that 'runs' each task without storing anything (no simulator needed)."""

    description = "2 pretend processes"

    def run(self, tasks: list[tuple[Task, tuple[RunPayload, ...]]],
            store_path: Path) -> Iterator[TaskResult]:
        for task, _prefix in tasks:
            yield TaskResult(task, (), 0, 0.0)


def test_a_campaign_session_is_no_run_and_the_report_still_shows_its_wall_time(tmp_path):
    store = tmp_path / "runs.db"
    spec = CampaignSpec("ablation", name="objects-5+5", objects=("chips_can",), reps=1,
                        n_init=5, iterations=5)
    report = run_campaign(spec, store, backend=NothingBackend())
    assert report.results

    listed = CliRunner().invoke(app, ["runs", "list", "--store", str(store), "--format",
                                      "json"])
    exported = CliRunner().invoke(app, ["runs", "export", "--store", str(store), "--format",
                                        "json"])
    assert listed.exit_code == 0 and exported.exit_code == 0, listed.output + exported.output
    assert [(r["name"], r["n_trials"]) for r in json.loads(listed.output)] == [
        ("objects-5+5", 0)]
    assert [run["trials"] for run in json.loads(exported.output)["runs"]] == [[]]

    with ReadOnlyRunStore(store) as opened:
        data = load_campaign(opened, "objects-5+5")
    assert data.wall_time == report.wall_time > 0.0
    [session] = data.sessions
    assert session.backend == "2 pretend processes" and session.machine["cores"] >= 1
    assert session.details["tasks_run"] == len(report.results)
    text = campaign_section(data, tmp_path, "figures", gallery=False)
    assert f"- Wall time: {report.wall_time:.0f} s over 1 invocation(s)" in text
    assert "2 pretend processes" in text
