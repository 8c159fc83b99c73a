"""Worker processes: how many (checked), and how they start: one BLAS/OpenMP thread each, so
N workers use N cores, and without the parent's main module."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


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
    """While worker processes spawn: :func:`worker_environment` in this process's environment
    (they inherit it), and the main module hidden from them; both restored after.

    A spawned process normally imports the parent's main module first (for the functions it
    may be sent), so a user's script that starts workers without an ``if __name__ ==
    "__main__":`` guard would run again in every worker and break its start. graspbo's
    workers run only graspbo's own functions on graspbo's own objects, so they are spawned as
    if from an interactive session, which imports no main module: such a script needs no
    guard. Only processes started inside this context are affected.
    """
    saved = {name: os.environ.get(name) for name in worker_environment()}
    os.environ.update(worker_environment())
    try:
        with _main_module_hidden():
            yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


@contextmanager
def _main_module_hidden() -> Iterator[None]:
    """Remove the main module's ``__file__`` and ``__spec__``, what a spawned process reads
    to import it (:mod:`multiprocessing.spawn`), and put them back after."""
    main = sys.modules.get("__main__")
    if main is None:
        yield
        return
    hidden: dict[str, Any] = {name: vars(main)[name] for name in ("__file__", "__spec__")
                              if name in vars(main)}
    vars(main).pop("__file__", None)
    main.__spec__ = None
    try:
        yield
    finally:
        vars(main).update(hidden)
        if "__spec__" not in hidden:
            del main.__spec__
