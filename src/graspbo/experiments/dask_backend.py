"""A Dask distributed backend: each optimization is one task on the cluster.

Workers need not see the campaign's store: each task runs in a temporary store on its worker,
seeded with the trials the campaign already has, and returns all of its trials; they are written
into the campaign's store as each task finishes. A worker that dies has its task rescheduled by
the scheduler on another worker (and a task that raises is retried), starting again from what
the campaign's store held when it was submitted, so nothing already stored is lost.

Dask's nannies start workers with one BLAS/OpenMP thread (its default
``distributed.nanny.pre-spawn-environ``); start workers with ``--nthreads 1`` so one worker
runs one simulation at a time.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

from graspbo.experiments.tasks import RunPayload, Task, TaskResult, run_task

INSTALL_HINT = "the Dask backend needs dask.distributed: install graspbo[dask]"


class DaskUnavailableError(ImportError):
    """dask.distributed is not installed."""


def _distributed() -> Any:
    try:
        import distributed
    except ImportError as error:
        raise DaskUnavailableError(f"{INSTALL_HINT} ({error})") from None
    return distributed


class DaskBackend:
    """Runs tasks on a Dask cluster.

    Parameters
    ----------
    address : str or None
        Scheduler address (``tcp://host:8786``); ignored when ``client`` is given.
    client : distributed.Client or None
        An existing client to submit to (it is not closed).
    retries : int
        Times a task that raised is retried, default 2 (a dead worker's task is rescheduled by
        the scheduler independently of this).
    """

    def __init__(self, address: str | None = None, *, client: Any = None,
                 retries: int = 2) -> None:
        self._distributed = _distributed()
        if client is None and not address:
            raise ValueError("give the address of a Dask scheduler (tcp://host:port)")
        self.address = address
        self.client = client
        self.retries = int(retries)

    @property
    def description(self) -> str:
        """What ran the tasks."""
        address = self.address or getattr(getattr(self.client, "scheduler", None), "address", "")
        return f"dask cluster {address}".strip()

    def run(self, tasks: list[tuple[Task, tuple[RunPayload, ...]]],
            store_path: Path) -> Iterator[TaskResult]:
        """Submit every task and yield the results as they finish."""
        if not tasks:
            return
        distributed = self._distributed
        client = self.client
        owned = client is None
        if owned:
            try:
                client = distributed.Client(self.address, timeout=30)
            except OSError as error:
                raise ConnectionError(
                    f"cannot reach the Dask scheduler at {self.address}: {error}"
                ) from None
        try:
            futures = [
                client.submit(run_task, task, None, prefix, pure=False, retries=self.retries,
                              key=f"graspbo-{task.run}")
                for task, prefix in tasks
            ]
            for future in distributed.as_completed(futures):
                yield future.result()
                future.release()
        finally:
            if owned:
                client.close()
