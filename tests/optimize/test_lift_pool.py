"""Lifts shared with worker processes: in order, and finished here when a worker fails."""

from __future__ import annotations

import pytest

from graspbo.optimize import OptimizeConfig
from graspbo.optimize.lift_pool import LiftJob, shared_lifts
from graspbo.outcome import LiftResult


def scripted(job: LiftJob) -> tuple[LiftResult, float]:
    """A lift made here: it holds on even attempts."""
    _pose, attempt = job
    return LiftResult(success=attempt % 2 == 0, rise=float(attempt), slip=0.0,
                      reason=None), 0.0


JOBS = [({"position": [0.0, 0.0, 0.1]}, attempt) for attempt in range(6)]


def test_one_worker_is_this_process():
    results = list(shared_lifts(OptimizeConfig(), JOBS, 1, scripted))
    assert [r.rise for r, _ in results] == [float(a) for _, a in JOBS]


def test_a_worker_that_cannot_build_its_world_leaves_the_lifts_to_this_process(tmp_path):
    # the worker's world is built from the config: a missing mesh makes every worker fail
    config = OptimizeConfig(object=str(tmp_path / "missing.obj"), mode="free")
    with pytest.warns(RuntimeWarning, match="lift worker stopped"):
        results = list(shared_lifts(config, JOBS, 2, scripted))
    assert [r.rise for r, _ in results] == [float(a) for _, a in JOBS]  # every job, in order
    assert [r.success for r, _ in results] == [a % 2 == 0 for _, a in JOBS]


def test_workers_are_counted_from_one():
    with pytest.raises(ValueError, match="workers"):
        list(shared_lifts(OptimizeConfig(), JOBS, 0, scripted))
