"""Lift tests in worker processes, each with its own copy of a run's perturbed world.

A perturbed world's lift depends only on the pose and the attempt number (its draws are seeded
by them, and every execution starts from the same scene; see :mod:`graspbo.sim.perturbed`), so
a check's lifts can be spread over processes and give what one process gives, lift for lift.
Workers are spawned (PyBullet clients do not survive a fork) with one BLAS thread each, build
the world once from its spec, and lift the poses handed to them, while the calling
process lifts too; it receives the results in the order it asked for them and stores them
itself.
"""

from __future__ import annotations

import multiprocessing
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from graspbo.choices import CheckTest
from graspbo.objective.frames import pose_from_dict
from graspbo.outcome import GraspPose, LiftResult, TransportResult
from graspbo.workers import checked_workers, spawning_workers
from graspbo.world import WorldSpec, build_world

#: A lift to make: the pose (as stored with a trial) and the attempt number.
LiftJob = tuple[dict[str, Any], int]
#: What a lift job gives: the lift test's result, or the transport test's.
TestResult = LiftResult | TransportResult


class RepeatedLift(Protocol):
    """Lift (and transport) tests that differ from attempt to attempt (a perturbed world, a
    real robot)."""

    def lift(self, pose: GraspPose, *, attempt: int = 0) -> LiftResult: ...

    def transport(self, pose: GraspPose, *, attempt: int = 0) -> TransportResult: ...


def attempt_test(world: RepeatedLift, pose: GraspPose, attempt: int,
                 test: CheckTest) -> TestResult:
    """Attempt ``attempt`` of ``test`` on ``pose`` in ``world``: its lift test, or its
    transport test (the lift, then the carry)."""
    if test == "transport":
        return world.transport(pose, attempt=attempt)
    return world.lift(pose, attempt=attempt)

_world: Any = None  # the worker's perturbed world (RepeatedLift), built by _start_worker
_test: CheckTest = "lift"  # what the worker does with a pose: its world's method of that name


def _start_worker(world: WorldSpec, test: CheckTest) -> None:
    """Build the check's perturbed world in this worker process, to ``test`` poses in."""
    global _world, _test
    _world = build_world(world)
    _test = test


def _lift(job: LiftJob) -> tuple[TestResult, float]:
    """One lift in the worker's world, and its seconds."""
    pose, attempt = job
    start = time.perf_counter()
    result = attempt_test(_world, pose_from_dict(pose), attempt, _test)
    return result, time.perf_counter() - start


def _refused() -> Future[tuple[TestResult, float]]:
    """A future standing for a job a broken pool refused."""
    future: Future[tuple[TestResult, float]] = Future()
    future.set_exception(BrokenProcessPool("the lift workers stopped before taking this lift"))
    return future


def shared_lifts(world: WorldSpec, jobs: Sequence[LiftJob], workers: int,
                 lift_here: Callable[[LiftJob], tuple[TestResult, float]],
                 test: CheckTest = "lift",
                 ) -> Iterator[tuple[TestResult, float]]:
    """Lift (``test`` ``"lift"``, or lift and carry: ``"transport"``) every job's pose in
    ``workers`` processes, this one included; yield ``(result, seconds)`` per job, in the order
    of ``jobs`` (each as soon as it and the ones before it are done).

    The ``workers - 1`` spawned processes take the jobs from the front; while the next result
    is not ready, this process lifts the last jobs none of them has taken, with ``lift_here``
    (so it works while they start up). Each spawned process builds the perturbed world
    ``world`` (:func:`graspbo.world.build_world`), which must be the one ``lift_here`` lifts
    in; if a worker dies (or cannot build it), this process lifts the jobs left, with a
    warning. The pool is shut down when the iterator is exhausted or closed.
    """
    workers = checked_workers(workers)
    if workers == 1 or len(jobs) < 2:
        for job in jobs:
            yield lift_here(job)
        return
    pool = ProcessPoolExecutor(max_workers=min(workers - 1, len(jobs) - 1),
                               mp_context=multiprocessing.get_context("spawn"),
                               initializer=_start_worker, initargs=(world, test))
    with pool:
        with spawning_workers():  # the workers spawn as the jobs are submitted
            try:
                futures = [pool.submit(_lift, job) for job in jobs]
            except BrokenProcessPool:  # a worker failed already: every job is lifted here
                futures = [_refused() for _ in jobs]
        here: dict[int, tuple[TestResult, float]] = {}
        last = len(jobs) - 1  # the last job not yet taken from the pool's queue
        broken = False
        try:
            for i, future in enumerate(futures):
                while i not in here and not future.done() and last > i \
                        and futures[last].cancel():
                    here[last] = lift_here(jobs[last])
                    last -= 1
                if i in here:
                    yield here.pop(i)
                    continue
                try:
                    result = future.result()
                except BrokenProcessPool as error:  # a worker died: the rest are lifted here
                    if not broken:
                        warnings.warn(f"a lift worker stopped ({error}); lifting the rest in "
                                      "this process", RuntimeWarning, stacklevel=2)
                    broken = True
                    result = lift_here(jobs[i])
                yield result
        finally:
            for future in futures:
                future.cancel()


__all__ = ["LiftJob", "TestResult", "shared_lifts"]
