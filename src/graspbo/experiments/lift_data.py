"""The lift outcomes a run store holds: the data of the Q_m weight fit
(:mod:`graspbo.experiments.weight_fit`).

The data are the lift tests a run store already holds: a campaign's lift runs
(``<run>/lift-real``, ``<run>/lift-touching``) and robustness checks (``<run>/robustness``),
each lift naming the trial of the parent run it lifted (whose components hold the normalized
metrics); the object is the parent run's ``object`` setting. A child run whose config names the
``"test"`` ``"transport"`` (a check made with ``--check transport``, a benchmark's fresh
transports ``<run>/fresh``) holds transport outcomes instead: an attempt succeeds when the
object was lifted and carried (:mod:`graspbo.sim.transport`). One test's outcomes are read at
a time; by default the transports when the store holds any, else the lifts. A grasp without
force closure has ``Q_m = 0`` whatever the weights, so only force-closure grasps enter; a
check's lifts in the other engine (their ``engine`` component) do not, as the grasp's metrics
are the run engine's. A store
whose grasps were scored before ``sup`` was recorded is fitted over the four metrics alone
(:attr:`LiftOutcomes.terms`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from graspbo.choices import CHECK_TESTS, QUALITY_TERMS, CheckTest
from graspbo.experiments.tasks import LIFT_REAL, LIFT_TRIALS
from graspbo.objective import records_force_closure
from graspbo.optimize.robustness import ROBUSTNESS_RUN
from graspbo.store import RunReader

#: Child run of fresh perturbed transports of a run's answer and best-y trial
#: (``bench/robust_answers.py``).
FRESH_RUN = "fresh"
#: Child runs whose trials are lift (or transport) outcomes of a trial of their parent run.
LIFT_RUN_SUFFIXES = (LIFT_REAL, LIFT_TRIALS, ROBUSTNESS_RUN, FRESH_RUN)
#: Reasons of a failed attempt that say nothing of the grasp: the arm could not follow the
#: carry's path (:meth:`graspbo.sim.mounts.ArmMount.path_drive`); such attempts are left out.
NOT_THE_GRASPS = ("transport_unreachable",)
#: The object name of outcomes whose parent run names none (e.g. a robot study).
UNNAMED_OBJECT = "(unnamed)"


class InsufficientDataError(ValueError):
    """Too few lift outcomes (or only lifts, or only drops) to fit and validate weights."""


@dataclass(frozen=True)
class LiftOutcomes:
    """Lift outcomes of force-closure grasps, one row per lift attempt.

    Attributes
    ----------
    features : ndarray of shape (n, len(terms))
        The lifted grasp's normalized metrics, one column per term.
    success : ndarray of shape (n,), bool
        Whether the attempt lifted the object.
    groups : ndarray of shape (n,), int
        Which grasp was lifted (one id per parent run and trial).
    objects : ndarray of shape (n,), int
        Which object was lifted, an index into ``object_names``.
    object_names : tuple of str
        The objects, sorted.
    excluded_by_object : dict of str to int
        Per object, the lift outcomes left out: their grasp had no force closure, its trial is
        not stored, or the attempt failed for a reason of :data:`NOT_THE_GRASPS`.
    terms : tuple of str
        The metric of each column of ``features``: the terms of
        :data:`graspbo.choices.QUALITY_TERMS` every lifted grasp's record holds (the paper's
        four always; ``sup`` and ``res`` unless some record predates them).
    test : {"lift", "transport"}
        The test the outcomes are of: ``success`` is a lift, or a lift and a carry.
    """

    features: np.ndarray
    success: np.ndarray
    groups: np.ndarray
    objects: np.ndarray
    object_names: tuple[str, ...]
    excluded_by_object: dict[str, int] = field(default_factory=dict)
    terms: tuple[str, ...] = QUALITY_TERMS
    test: CheckTest = "lift"

    def __post_init__(self) -> None:
        columns = self.features.shape[1] if self.features.ndim == 2 else -1
        if columns != len(self.terms):
            raise ValueError(f"{columns} feature columns for {len(self.terms)} terms "
                             f"{self.terms}")

    @property
    def n_grasps(self) -> int:
        """Distinct grasps lifted."""
        return int(np.unique(self.groups).size)

    @property
    def excluded(self) -> int:
        """Lift outcomes left out, of every object."""
        return sum(self.excluded_by_object.values())

    def of_object(self, name: str) -> LiftOutcomes:
        """The outcomes of object ``name`` alone.

        Raises
        ------
        InsufficientDataError
            When the outcomes hold no lift of that object.
        """
        if name not in self.object_names:
            known = ", ".join(self.object_names) or "none"
            raise InsufficientDataError(f"no lift outcomes of object {name!r} (objects: {known})")
        keep = self.objects == self.object_names.index(name)
        excluded = {name: self.excluded_by_object[name]} if name in self.excluded_by_object else {}
        return LiftOutcomes(self.features[keep], self.success[keep], self.groups[keep],
                            np.zeros(int(keep.sum()), dtype=int), (name,), excluded,
                            self.terms, self.test)


def run_test(config: dict[str, Any]) -> CheckTest:
    """The test a lift or robustness child run's attempts are of: its config's ``"test"``,
    ``"lift"`` when it names none (every run from before the transport test).

    Raises
    ------
    ValueError
        When the config names a test that is not one of :data:`graspbo.choices.CHECK_TESTS`.
    """
    test = config.get("test", "lift")
    for known in CHECK_TESTS:
        if test == known:
            return known
    raise ValueError(f"unknown test {test!r} in a child run's config")


def lift_outcomes(store: RunReader, test: CheckTest | None = None) -> LiftOutcomes:
    """Every lift (or transport) outcome of a force-closure grasp in ``store`` (module
    docstring).

    Parameters
    ----------
    store : RunReader
        The store holding optimization runs and their lift and robustness child runs.
    test : {"lift", "transport"} or None
        The outcomes to read: the child runs of that test; ``None`` (default): the transports
        when some child run holds them, else the lifts.
    """
    runs = {run.name: run for run in store.list_runs()}
    children = {name: run_test(runs[name].config) for name in sorted(runs)
                if name.rpartition("/")[2] in LIFT_RUN_SUFFIXES
                and name.rpartition("/")[0] in runs}
    if test is None:
        test = "transport" if "transport" in children.values() else "lift"
    parents: dict[str, dict[int, dict]] = {}
    rows: list[dict[str, Any]] = []
    success: list[bool] = []
    groups: list[int] = []
    objects: list[str] = []
    group_ids: dict[tuple[str, int], int] = {}
    excluded: dict[str, int] = {}
    for name in (child for child, its_test in children.items() if its_test == test):
        parent = name.rpartition("/")[0]
        if parent not in parents:
            parents[parent] = {t.index: t.components for t in store.trials(parent)}
        lifted_object = str(runs[parent].config.get("object") or UNNAMED_OBJECT)
        for lift in store.trials(name):
            if lift.components.get("engine") is not None:
                continue  # a lift in the other engine: not the outcome its metrics describe
            index = int(lift.components["trial"])
            lifted = parents[parent].get(index)
            if (lifted is None or not records_force_closure(lifted)
                    or lift.components.get("reason") in NOT_THE_GRASPS):
                excluded[lifted_object] = excluded.get(lifted_object, 0) + 1
                continue
            rows.append(lifted)
            success.append(bool(lift.components["success"]))
            groups.append(group_ids.setdefault((parent, index), len(group_ids)))
            objects.append(lifted_object)
    names, object_index = np.unique(np.asarray(objects, dtype=str), return_inverse=True)
    terms = tuple(term for term in QUALITY_TERMS if all(term in row for row in rows))
    features = [[float(row[term]) for term in terms] for row in rows]
    return LiftOutcomes(np.asarray(features, dtype=float).reshape(-1, len(terms)),
                        np.asarray(success, dtype=bool), np.asarray(groups, dtype=int),
                        np.asarray(object_index, dtype=int).reshape(-1),
                        tuple(str(n) for n in names), excluded, terms, test)


def join_outcomes(parts: Sequence[LiftOutcomes]) -> LiftOutcomes:
    """The outcomes of several stores as one: objects matched by name, grasps kept apart, the
    terms every part holds.

    Raises
    ------
    ValueError
        When there are no parts, or they are of different tests.
    """
    if not parts:
        raise ValueError("no outcomes to join")
    tests = {part.test for part in parts}
    if len(tests) > 1:
        raise ValueError(f"outcomes of different tests ({', '.join(sorted(tests))}) do not join")
    names = tuple(sorted({name for part in parts for name in part.object_names}))
    terms = tuple(term for term in QUALITY_TERMS if all(term in part.terms for part in parts))
    features, objects, groups = [], [], []
    excluded: dict[str, int] = {}
    offset = 0
    for part in parts:
        columns = [part.terms.index(term) for term in terms]
        features.append(part.features[:, columns])
        index = np.asarray([names.index(name) for name in part.object_names], dtype=int)
        objects.append(index[part.objects])
        groups.append(part.groups + offset)
        offset += int(part.groups.max()) + 1 if part.groups.size else 0
        for name, count in part.excluded_by_object.items():
            excluded[name] = excluded.get(name, 0) + count
    return LiftOutcomes(np.vstack(features), np.concatenate([p.success for p in parts]),
                        np.concatenate(groups), np.concatenate(objects), names, excluded,
                        terms, parts[0].test)


__all__ = [
    "FRESH_RUN",
    "LIFT_RUN_SUFFIXES",
    "NOT_THE_GRASPS",
    "UNNAMED_OBJECT",
    "InsufficientDataError",
    "LiftOutcomes",
    "join_outcomes",
    "lift_outcomes",
    "run_test",
]
