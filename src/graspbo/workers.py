"""Worker processes: how many (checked), and their environment: one BLAS/OpenMP thread each,
so N workers use N cores."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager


def checked_workers(workers: int) -> int:
    """``workers`` as an integer, if it is one ``>= 1``.

    Raises
    ------
    ValueError
        For anything else (a bool, a fraction, zero or less).
    """
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


def worker_environment() -> dict[str, str]:
    """Environment variables of a worker process: one thread for every BLAS/OpenMP library."""
    return {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                    "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
                                    "NUMEXPR_NUM_THREADS")}


@contextmanager
def spawning_workers() -> Iterator[None]:
    """Set :func:`worker_environment` in this process's environment while worker processes
    spawn (they inherit it), and restore it after."""
    saved = {name: os.environ.get(name) for name in worker_environment()}
    os.environ.update(worker_environment())
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
