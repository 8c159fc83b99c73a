"""Lifts shared with worker processes: in order, and finished here when a worker fails."""

from __future__ import annotations

import subprocess
import sys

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
    results = list(shared_lifts(OptimizeConfig().world, JOBS, 1, scripted))
    assert [r.rise for r, _ in results] == [float(a) for _, a in JOBS]


def test_a_worker_that_cannot_build_its_world_leaves_the_lifts_to_this_process(tmp_path):
    # the worker's world is built from its spec: a missing mesh makes every worker fail
    config = OptimizeConfig(object=str(tmp_path / "missing.obj"), mode="free")
    with pytest.warns(RuntimeWarning, match="lift worker stopped"):
        results = list(shared_lifts(config.world, JOBS, 2, scripted))
    assert [r.rise for r, _ in results] == [float(a) for _, a in JOBS]  # every job, in order
    assert [r.success for r, _ in results] == [a % 2 == 0 for _, a in JOBS]


def test_workers_are_counted_from_one():
    with pytest.raises(ValueError, match="workers"):
        list(shared_lifts(OptimizeConfig().world, JOBS, 0, scripted))


UNGUARDED_SCRIPT = """
import time
import warnings

from graspbo.objective.frames import pose_to_dict
from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.lift_pool import shared_lifts
from graspbo.outcome import LiftResult
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import PerturbationSpec

warnings.simplefilter("error")  # a worker that fails to start warns: fail the script
config = OptimizeConfig(object="mustard_bottle", mode="free")
with GraspProblem(config) as problem:
    pose = pose_to_dict(top_grasp_pose(problem.executor))


def slow_here(job):
    time.sleep(1.0)  # leaves the workers time to start and take lifts
    return LiftResult(success=False, rise=-1.0, slip=0.0, reason="here"), 0.0


results = list(shared_lifts(config.world.perturbed(PerturbationSpec()),
                            [(pose, attempt) for attempt in range(8)], 2, slow_here))
print("lifted by a worker:", sum(result.reason != "here" for result, _ in results))
"""


@pytest.mark.slow
def test_a_script_without_a_main_guard_gets_its_workers(tmp_path):
    # a spawned worker that imported the script as its main module would run it again and
    # fail to start; the workers skip the main module, so the script needs no guard
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED_SCRIPT)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    lifted = int(done.stdout.rsplit(":", 1)[1])
    assert 1 <= lifted <= 7  # the worker lifted from the front, this process from the back
