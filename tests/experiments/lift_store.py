"""A run store of synthetic lift outcomes with known (w, a_o, b), written as campaigns and
robustness checks write theirs."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy import special

from graspbo.choices import QUALITY_TERMS
from graspbo.experiments.lift_data import FRESH_RUN
from graspbo.objective import records_force_closure
from graspbo.store import RunStore, TrialRecord

TRUE_WEIGHTS = (0.6, 0.0, 0.0, 0.4)
TRUE_A, TRUE_B = -5.0, 10.0
#: Two objects that confound a fit blind to the object: the brick's grasps have the higher
#: metrics (features in [0.5, 1] against [0, 0.5]) and lift less often (about 15 % of its
#: grasps against 85 %). Name, intercept, lowest feature value.
CONFOUNDED = (("brick", TRUE_A - 4.5, 0.5), ("can", TRUE_A + 4.5, 0.0))


def write_lift_store(path: Path, *, runs: int = 40, grasps: int = 8, attempts: int = 3,
                     seed: int = 0, weights=TRUE_WEIGHTS, a: float = TRUE_A,
                     b: float = TRUE_B,
                     objects: tuple[tuple[str, float, float], ...] | None = None) -> RunStore:
    """Parent runs of force-closure trials (and one without closure each), every closing trial
    lifted ``attempts`` times in a ``robustness`` child run, except the last, which goes to
    ``lift-real`` (and once more to ``lift-touching``); outcomes drawn from the model.

    Without ``objects`` every run's object is "thing", with intercept ``a`` and features
    uniform in [0, 1]; with ``objects`` (name, intercept, low) the runs take them in turn, each
    with its intercept and features uniform in [low, low + 0.5]. The trials record the first
    ``len(weights)`` of :data:`QUALITY_TERMS` (four weights: a store from before ``sup``).
    """
    terms = QUALITY_TERMS[:len(weights)]
    rng = np.random.default_rng(seed)
    store = RunStore(path)
    kinds = objects if objects is not None else (("thing", a, 0.0),)
    for r in range(runs):
        run = f"camp/cell{r}/s{r}"
        name, a, low = kinds[r % len(kinds)]
        store.create_run(run, {"kind": "synthetic", "object": name}, r)
        width = 1.0 if objects is None else 0.5
        features = rng.uniform(low, low + width, (grasps, len(terms)))
        for index, metrics in enumerate(features):
            components = dict(zip(terms, map(float, metrics), strict=True))
            store.append_trial(run, TrialRecord(index=index, phase="init", x=(0.0,), y=0.5,
                                                components={**components, "Q_f": 1.0}))
        store.append_trial(run, TrialRecord(index=grasps, phase="bo", x=(0.0,), y=0.0,
                                            components={**dict.fromkeys(terms, 0.9),
                                                        "Q_f": 0.0}))
        p = special.expit(a + b * features @ np.asarray(weights))
        lifts = rng.uniform(size=(grasps, attempts)) < p[:, None]
        for child, trials in (("robustness", range(grasps - 1)), ("lift-real", [grasps - 1])):
            name = f"{run}/{child}"
            store.create_run(name, {"kind": child, "run": run})
            count = 0
            for trial in trials:
                for attempt in range(attempts):
                    success = bool(lifts[trial, attempt])
                    store.append_trial(name, TrialRecord(
                        index=count, phase="init", x=(0.0,), y=float(success),
                        components={"trial": trial, "attempt": attempt + 1,
                                    "success": success}))
                    count += 1
            store.finish_run(name)
        touching = f"{run}/lift-touching"
        store.create_run(touching, {"kind": "lift-touching"})
        for count, trial in enumerate((grasps, grasps - 1)):  # no closure: left out
            success = bool(rng.uniform() < p[trial if trial < grasps else 0])
            store.append_trial(touching, TrialRecord(
                index=count, phase="init", x=(0.0,), y=float(success),
                components={"trial": trial, "attempt": 0, "success": success}))
    return store


def add_transports(store: RunStore, carried: Callable[[int], bool]) -> int:
    """A ``fresh`` child run of transport outcomes for every parent run of
    :func:`write_lift_store`'s store, one attempt of each of its trials (``carried(trial)``
    each); returns how many are of force-closure grasps."""
    count = 0
    for run in [r.name for r in store.list_runs() if r.name.count("/") == 2]:
        trials = store.trials(run)
        name = f"{run}/{FRESH_RUN}"
        store.create_run(name, {"kind": FRESH_RUN, "run": run, "test": "transport"})
        for trial in trials:
            success = carried(trial.index)
            store.append_trial(name, TrialRecord(
                index=trial.index, phase="init", x=(0.0,), y=float(success),
                components={"trial": trial.index, "attempt": 101, "success": success}))
            count += records_force_closure(trial.components)
    return count
