"""Campaigns end to end on tiny budgets: every preset, skip, resume, identical across backends."""

from __future__ import annotations

import os
import signal
import time

import pytest

from graspbo.experiments import (
    CampaignConflictError,
    CampaignSpec,
    LocalPoolBackend,
    run_campaign,
)
from graspbo.optimize import GraspProblem
from graspbo.store import RunStore


def _trials(store_path, name):
    """Every stored trial of a campaign as comparable tuples, by run name."""
    with RunStore(store_path) as store:
        return {run.name: [(t.index, t.x, t.y, t.components.get("y_simple"))
                           for t in store.trials(run.name)]
                for run in store.list_runs()
                if run.name.startswith(f"{name}/")}


@pytest.fixture(scope="module")
def serial_store(tmp_path_factory, ycb_dir):
    """The reference: a small metrics campaign run in this process."""
    path = tmp_path_factory.mktemp("serial") / "runs.db"
    spec = CampaignSpec("metrics", objects=("chips_can",), ycb_dir=ycb_dir, reps=1, n_init=3,
                        iterations=2, mode="free")
    report = run_campaign(spec, path)
    assert report.total == 4 and len(report.results) == 4
    return path, spec


def test_rerun_skips_finished_optimizations(serial_store) -> None:
    path, spec = serial_store
    before = _trials(path, spec.campaign_name)
    report = run_campaign(spec, path)
    assert report.skipped == report.total == 4 and not report.results
    assert _trials(path, spec.campaign_name) == before


def test_same_name_with_other_settings_is_refused(serial_store) -> None:
    path, spec = serial_store
    with pytest.raises(CampaignConflictError,
                       match=r"other settings: seed 0 \(now 5\); give another --name"):
        run_campaign(CampaignSpec("metrics", name=spec.campaign_name, seed=5, mode="free",
                                  n_init=3, iterations=2, ycb_dir=spec.ycb_dir), path)


def test_a_name_taken_by_a_run_of_another_kind_is_refused(tmp_path) -> None:
    path = tmp_path / "runs.db"
    with RunStore(path) as store:
        store.create_run("taken", {"kind": "optimize", "object": "mug"}, 0)
    with pytest.raises(CampaignConflictError,
                       match=r"run 'taken' in .* is of kind 'optimize', not a campaign; give"):
        run_campaign(CampaignSpec("metrics", name="taken", mode="free", n_init=3,
                                  iterations=2), path)
    with RunStore(path) as store:
        assert [run.name for run in store.list_runs()] == ["taken"]


def test_interrupted_campaign_resumes_partial_runs_exactly(tmp_path, serial_store,
                                                           monkeypatch) -> None:
    reference_path, spec = serial_store
    path = tmp_path / "runs.db"
    calls = {"n": 0}
    original = GraspProblem.evaluate

    def crashing(self, x, **kwargs):
        calls["n"] += 1
        if calls["n"] == 13:  # in the middle of the third optimization
            raise KeyboardInterrupt
        return original(self, x, **kwargs)

    monkeypatch.setattr(GraspProblem, "evaluate", crashing)
    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, path)
    monkeypatch.setattr(GraspProblem, "evaluate", original)
    with RunStore(path) as store:
        partial = [r for r in store.list_runs() if r.status == "running" and "/r" in r.name]
        assert len(partial) == 1 and partial[0].n_trials == 2
        kept = [(t.index, t.created) for t in store.trials(partial[0].name)]
    report = run_campaign(spec, path)
    assert report.skipped == 2 and len(report.results) == 2
    with RunStore(path) as store:
        resumed = store.trials(partial[0].name)
    assert [(t.index, t.created) for t in resumed[:2]] == kept
    assert _trials(path, spec.campaign_name) == _trials(reference_path, spec.campaign_name)


@pytest.mark.slow
def test_two_local_workers_give_identical_results(tmp_path, serial_store) -> None:
    reference_path, spec = serial_store
    path = tmp_path / "runs.db"
    report = run_campaign(spec, path, backend=LocalPoolBackend(2))
    assert len(report.results) == 4
    assert _trials(path, spec.campaign_name) == _trials(reference_path, spec.campaign_name)


@pytest.mark.slow
def test_dask_cluster_survives_a_killed_worker_with_identical_results(tmp_path,
                                                                      serial_store) -> None:
    distributed = pytest.importorskip("distributed")
    from graspbo.experiments.dask_backend import DaskBackend

    reference_path, spec = serial_store
    path = tmp_path / "runs.db"
    killed = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:

        def kill_a_busy_worker(result, done, total) -> None:
            if killed:
                return
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline:
                busy = [w for w, keys in client.processing().items() if keys]
                if busy:
                    pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
                time.sleep(0.01)

        report = run_campaign(spec, path, backend=DaskBackend(client=client),
                              on_result=kill_a_busy_worker)
    assert killed, "no worker was busy to be killed"
    assert len(report.results) == 4
    assert _trials(path, spec.campaign_name) == _trials(reference_path, spec.campaign_name)


def test_missing_dask_gives_an_install_hint(monkeypatch) -> None:
    import builtins

    from graspbo.experiments import dask_backend

    real_import = builtins.__import__

    def no_dask(name, *args, **kwargs):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError("No module named 'distributed'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    with pytest.raises(dask_backend.DaskUnavailableError, match=r"install graspbo\[dask\]"):
        dask_backend.DaskBackend("tcp://127.0.0.1:1")


def test_task_resumes_from_a_prefix_in_a_private_store(serial_store) -> None:
    from dataclasses import replace

    from graspbo.experiments import plan
    from graspbo.experiments.tasks import read_payloads, run_task, write_payloads

    reference_path, spec = serial_store
    task = plan(spec)[1]
    with RunStore(reference_path) as store:
        (full,) = read_payloads(store, task.run_names())
    prefix = replace(full, trials=full.trials[:2], finished=False)
    result = run_task(task, None, (prefix,))
    (payload,) = result.runs
    assert result.new_trials == 3 and payload.finished
    assert [(t.index, t.x, t.y) for t in payload.trials] == [(t.index, t.x, t.y)
                                                             for t in full.trials]
    # The stored ones are copied (the private store stamps its own creation times), not re-run.
    assert [replace(t, created=None) for t in payload.trials[:2]] == [
        replace(t, created=None) for t in full.trials[:2]]

    forged = replace(full, trials=(replace(full.trials[0], y=full.trials[0].y + 1.0),))
    with RunStore(reference_path) as store, pytest.raises(ValueError, match="differs"):
        write_payloads(store, [forged])
