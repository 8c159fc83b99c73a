"""Trial builders shared by the run store tests."""

from __future__ import annotations

import numpy as np

from graspbo.store import TrialRecord


def make_trial(index: int, rng: np.random.Generator, *, phase: str = "init") -> TrialRecord:
    """A trial with random (seeded) values in every field."""
    x = rng.uniform(-1.0, 1.0, size=4)
    components = {
        "y": float(rng.uniform()),
        "Q_c": 1.0,
        "Q_f": float(rng.integers(0, 2)),
        "iso": float(rng.uniform()),
        "n_j": int(rng.integers(0, 5)),
        "force_closure": bool(rng.integers(0, 2)),
    }
    pose = {
        "position": rng.normal(size=3).tolist(),
        "orientation": rng.normal(size=4).tolist(),
        "stiffness": None,
        "params": {"x": float(x[0]), "roll": float(x[3])},
    }
    return TrialRecord(
        index=index,
        phase=phase,
        x=tuple(x.tolist()),
        y=float(rng.uniform()),
        components=components,
        pose=pose,
        failure=None if index % 3 else "object_lost",
        timings={"simulation": float(rng.uniform(0, 2)), "optimizer": float(rng.uniform())},
    )


def trial_for(index: int) -> TrialRecord:
    """The trial a worker stores at ``index``: a pure function of the index, to check it later."""
    return make_trial(index, np.random.default_rng(index), phase="init" if index < 5 else "bo")


def append_trials(path: str, run: str, indices: list[int], start, reported) -> None:
    """Worker process: wait for ``start``, then append ``trial_for(i)`` for each index in turn.

    After each append returns the index is put on the ``reported`` queue (when given), which is
    the moment an optimizer would be told the result.
    """
    from graspbo.store import RunStore

    start.wait(timeout=30)
    with RunStore(path) as store:
        store.ensure_run(run, {"run": run}, 0)
        for index in indices:
            store.append_trial(run, trial_for(index))
            if reported is not None:
                reported.put(index)


def ensure_shared_run(path: str, start, results) -> None:
    """Worker process: wait for ``start``, ensure the run "shared", report if it created it."""
    from graspbo.store import RunStore

    start.wait(timeout=30)
    with RunStore(path) as store:
        _, created = store.ensure_run("shared", {}, 0)
    results.put(created)


def append_killed_at(path: str, run: str, trial, statement: str) -> None:
    """Worker process: append ``trial`` to ``run`` and SIGKILL itself as the store is about to
    run the first SQL statement starting with ``statement`` (inside the append's transaction).
    """
    import os
    import signal

    from graspbo.store import RunStore

    def kill_at(sql: str) -> None:
        if sql.lstrip().upper().startswith(statement):
            os.kill(os.getpid(), signal.SIGKILL)

    with RunStore(path) as store:
        store._db.set_trace_callback(kill_at)
        store.append_trial(run, trial)
