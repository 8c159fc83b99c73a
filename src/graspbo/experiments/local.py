"""A local process pool backend: one PyBullet client per worker process, one BLAS thread each."""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path

from graspbo.experiments.tasks import RunPayload, Task, TaskResult, run_task
from graspbo.workers import checked_workers, spawning_workers


class LocalPoolBackend:
    """Runs tasks in ``workers`` fresh processes on this machine.

    Workers are spawned (not forked: PyBullet clients and BLAS thread pools do not survive a
    fork) with one BLAS/OpenMP thread each, write their trials straight into the campaign's
    store, and keep their simulation worlds across the tasks they run.

    Parameters
    ----------
    workers : int
        Number of worker processes, >= 1.
    """

    def __init__(self, workers: int) -> None:
        self.workers = checked_workers(workers)

    @property
    def description(self) -> str:
        """What ran the tasks."""
        return f"local pool of {self.workers} processes"

    def run(self, tasks: list[tuple[Task, tuple[RunPayload, ...]]],
            store_path: Path) -> Iterator[TaskResult]:
        """Yield each task's result as it finishes."""
        if not tasks:
            return
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(self.workers, len(tasks)),
                                 mp_context=context) as pool:
            with spawning_workers():  # the workers spawn as the tasks are submitted
                running: set[Future[TaskResult]] = {
                    pool.submit(run_task, task, str(store_path)) for task, _prefix in tasks
                }
            while running:
                finished, running = wait(running, return_when=FIRST_COMPLETED)
                for future in finished:
                    yield future.result()
