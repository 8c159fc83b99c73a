"""Runs of realistic shape (a 4-D pose, the components of an evaluation, failures) for the
dashboard tests and benchmark, written through :class:`graspbo.store.RunStore`."""

from __future__ import annotations

import math
from pathlib import Path

from graspbo.store import RunStore, TrialRecord

#: The failure reasons the simulator reports, cycled through by :func:`fake_trial`.
REASONS = ("workbench_collision", "outside_capability_map", "no_contact")


def fake_trial(index: int, *, n_init: int = 5, n_j: int = 0) -> TrialRecord:
    """Trial ``index`` of a fake run: deterministic, every fourth one a failure (y = 0); its
    hand starts with ``n_j`` links in the object."""
    x = (0.1 * math.sin(index), 0.1 * math.cos(1.3 * index), 0.05 + 0.02 * math.sin(0.7 * index),
         math.pi * math.sin(0.37 * index))
    failure = REASONS[index // 4 % len(REASONS)] if index % 4 == 1 else None
    q_m = 0.0 if failure else 0.3 + 0.3 * math.sin(0.9 * index) ** 2
    y = q_m * (1.0 - 0.3 * math.exp(-index / 10.0))
    components = {"AR": 0.0, "CP": 0.0, "CR": 0.0 if failure else 0.6, "Q_c": 1.0, "Q_f": 1.0,
                  "Q_m": q_m, "eps": q_m, "iso": 0.1, "kind": "gr", "n_c": 0 if failure else 9,
                  "n_j": n_j, "reason": failure, "uni": 0.3, "vol": 0.4, "y": y}
    pose = {"position": [x[0], x[1], x[2]], "orientation": [0.0, 0.0, 0.0, 1.0],
            "stiffness": None, "params": dict(zip(("x", "y", "z", "roll"), x, strict=True))}
    return TrialRecord(index=index, phase="init" if index < n_init else "bo", x=x, y=y,
                       components=components, pose=pose, failure=failure,
                       timings={"simulation": 0.4, "optimizer": 0.1})


def write_run(store: RunStore, name: str, n_trials: int, *, kind: str = "optimize",
              n_init: int = 5, finish: bool = True, n_j: int = 0, **settings: str) -> None:
    """Create the run ``name`` of config ``kind`` holding ``n_trials`` fake trials (each
    starting with ``n_j`` hand links in the object); its object the mug and its mode free
    unless ``settings`` say otherwise."""
    store.create_run(name, {"kind": kind, "n_init": n_init, "object": "mug", "mode": "free",
                            **settings}, seed=0)
    for index in range(n_trials):
        store.append_trial(name, fake_trial(index, n_init=n_init, n_j=n_j))
    if finish:
        store.finish_run(name)


def write_sample_store(path: Path) -> None:
    """A store with a finished run, a running study and a campaign of two runs."""
    with RunStore(path) as store:
        write_run(store, "mug-free", 12)
        write_run(store, "robot-study", 4, kind="study", finish=False)
        store.create_run("camp", {"kind": "campaign", "preset": "smoke"}, seed=0)
        write_run(store, "camp/mug/eps/r00", 6)
        write_run(store, "camp/mug/eps/r01", 3, finish=False)


def write_varied_store(path: Path) -> None:
    """:func:`write_sample_store`'s runs, and runs of other objects, modes and strategies
    (``drill-arm``, ``drill-arm-2``, ``drill-arm-3``), a run of one trial (``one-trial``) and
    a run whose process said it stopped (``stopped``)."""
    write_sample_store(path)
    with RunStore(path) as store:
        for name, n_trials in (("drill-arm", 8), ("drill-arm-2", 10), ("drill-arm-3", 6)):
            write_run(store, name, n_trials, object="power_drill", mode="arm",
                      strategy="paper")
        write_run(store, "one-trial", 1)
        write_run(store, "stopped", 3, finish=False)
        store.claim_run("stopped")
        store.release_run("stopped", "interrupted by Ctrl-C")
