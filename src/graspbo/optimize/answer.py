"""A run's answer: the grasp a user should execute, and how it was chosen.

With a robustness check (:mod:`graspbo.optimize.robustness`) the answer is the candidate that
lifted most often in the perturbed world (ties: the one reached at more further placements,
then the higher y), one that starts clear of the
object ahead of any that starts inside it; without one (a run made with
``--robustness 0``, a study of the service, a check not yet finished) it is the best-y trial,
and says so. Both the end of ``graspbo optimize`` and every reader of a store (``graspbo runs
best``, the dashboard, the service) build it here, so they cannot disagree: the check's answer
is rebuilt from the attempts stored in the child run ``<run>/robustness`` by the same rule the
check applied.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

from graspbo.choices import CheckTest
from graspbo.objective.pose_space import POSE_PARAMETERS
from graspbo.optimize.robustness import (
    NOTHING_TO_CHECK,
    ROBUSTNESS_RUN,
    CandidateRobustness,
    RobustnessReport,
    choose_answer,
    colliding_links,
    stored_reach,
)
from graspbo.optimize.summary_record import AnswerRecord
from graspbo.store import RunNotFoundError, RunReader, TrialRecord, best_trial

#: How an answer was chosen: by the robustness check's lifts, or as the highest y.
AnswerSource = Literal["robustness_check", "best_y"]


@dataclass(frozen=True)
class RunAnswer:
    """The grasp to execute, with the best-y trial beside it.

    Attributes
    ----------
    source : {"robustness_check", "best_y"}
        How ``trial`` was chosen.
    trial : TrialRecord
        The answer.
    best : TrialRecord
        The trial of the highest y (the same as ``trial`` when it is the answer).
    check : CandidateRobustness or None
        The answer's lifts in the check; ``None`` for a best-y answer.
    perturbation : str or None
        The check's perturbations, in words; ``None`` without a check.
    note : str or None
        Why a run with a check (begun or planned) answers by y: ``"check not finished"``,
        :data:`~graspbo.optimize.robustness.NOTHING_TO_CHECK`.
    test : {"lift", "transport"}
        What the check's attempts were: lifts, or lifts and carries.
    other_engine : str or None
        The other engine the check lifted its candidates in too (``check`` then holds the
        answer's lifts there); ``None`` when it did not.
    """

    source: AnswerSource
    trial: TrialRecord
    best: TrialRecord
    check: CandidateRobustness | None = None
    perturbation: str | None = None
    note: str | None = None
    test: CheckTest = "lift"
    other_engine: str | None = None

    @classmethod
    def of(cls, trials: Sequence[TrialRecord], report: RobustnessReport | None,
           note: str | None = None) -> RunAnswer:
        """The answer of a run of ``trials`` whose check (if any) reported ``report``.

        Raises
        ------
        ValueError
            ``trials`` is empty, or the report's answer is not among them.
        """
        best = best_trial(trials)
        if report is None or report.answer is None:
            if report is not None and note is None:
                note = NOTHING_TO_CHECK
            return cls("best_y", best, best, note=note)
        chosen = next((t for t in trials if t.index == report.answer.trial), None)
        if chosen is None:
            raise ValueError(f"the check's answer, trial #{report.answer.trial}, is not a "
                             "trial of the run")
        return cls("robustness_check", chosen, best, report.answer, report.perturbation,
                   test=report.test, other_engine=report.other_engine)

    @property
    def params(self) -> dict[str, float]:
        """The answer's optimized parameters by name, in the pose space's order (x, y, z,
        roll, then any other, as the store keeps them sorted by name)."""
        stored = (self.trial.pose or {}).get("params") or {}
        order = {name: rank for rank, name in enumerate(POSE_PARAMETERS)}
        names = sorted(stored, key=lambda name: (order.get(name, len(order)), name))
        return {str(name): float(stored[name]) for name in names}

    def headline(self) -> str:
        """One line: ``"trial #24, y 0.8123, lifts 5 of 5 (lift rate 48-100 % at 95 %)"``
        (``"...; 4 of 5 in MuJoCo"`` after it when the check lifted there too), or ``"trial
        #18, y 0.8609 (best y; not checked)"``."""
        text = f"trial #{self.trial.index}, y {self.trial.y:.4f}"
        if self.check is not None:
            return f"{text}, {self.check.text(self.test, self.other_engine)}"
        why = "not checked" if self.note is None else self.note
        return f"{text} (best y; {why})"

    def as_dict(self) -> AnswerRecord:
        """JSON-ready form, shared by the run summary, ``graspbo runs best`` and the service:
        ``source``, ``trial``, ``phase``, ``y``, ``pose`` (``position``, ``quaternion`` x, y, z,
        w, ``params``), ``lifts``, ``attempts``, ``lift_rate_interval``, ``perturbation``,
        ``note``, ``test``, the lifts in the other engine (``other_engine``, ``other_lifts``,
        ``other_attempts``, ``other_lift_rate_interval``; ``None`` without them), the hand links
        its pose starts with in the object (``colliding_links``, ``None`` without a check), at
        how many further placements the feasibility check accepts it (``reached`` of
        ``reach_draws``, ``None`` when not counted) and ``best_y`` (``trial``, ``y``,
        ``phase`` of the best-y trial)."""
        pose = self.trial.pose or {}
        check = self.check
        other = None if check is None or self.other_engine is None else check.other_interval
        return {
            "source": self.source,
            "trial": self.trial.index,
            "phase": self.trial.phase,
            "y": self.trial.y,
            "pose": {"position": pose.get("position"), "quaternion": pose.get("orientation"),
                     "params": self.params},
            "lifts": None if check is None else check.lifts,
            "attempts": None if check is None else check.attempts,
            "lift_rate_interval": None if check is None else list(check.interval),
            "perturbation": self.perturbation,
            "note": self.note,
            "test": self.test if self.check is not None else None,
            "other_engine": None if other is None else self.other_engine,
            "other_lifts": None if other is None or check is None else check.other_lifts,
            "other_attempts": None if other is None or check is None else check.other_attempts,
            "other_lift_rate_interval": None if other is None else list(other),
            "colliding_links": None if check is None else check.colliding_links,
            "reached": None if check is None else check.reached,
            "reach_draws": None if check is None or check.reached is None else check.reach_draws,
            "best_y": {"trial": self.best.index, "y": self.best.y, "phase": self.best.phase},
        }


def stored_check(store: RunReader, name: str,
                 trials: Sequence[TrialRecord] | None = None) -> RobustnessReport | None:
    """The finished robustness check of the run ``name``, rebuilt from its stored attempts;
    ``None`` when the run has no check or its check is not finished.

    Each candidate's lifts count its attempts numbered ``first_attempt`` to ``first_attempt +
    attempts - 1``; candidates are in the order of their first stored attempt (the check's
    order; an extended run's second check stores its new candidates after the first's), and
    the answer is the first of the highest rank (:func:`~graspbo.optimize.robustness.
    choose_answer`), as the check chose it, with the reach counts its config keeps. The
    other engine's attempts count when the check's record names that engine and every
    candidate has all of them.
    ``trials``: the run's trials when the caller has read them already (else read here).
    """
    try:
        child = store.get_run(f"{name}/{ROBUSTNESS_RUN}")
    except RunNotFoundError:
        return None
    if child.status != "finished":
        return None
    config = child.config
    attempts = int(config.get("attempts") or 0)
    first = int(config.get("first_attempt", 1))
    numbers = range(first, first + attempts)
    other = config.get("other_engine")
    lifts: dict[tuple[int, str | None], int] = {}
    tried: dict[tuple[int, str | None], int] = {}
    held: dict[int, int] = {}
    transport = config.get("test") == "transport"
    for attempt in store.trials(child.name):
        engine = attempt.components.get("engine")
        key = (int(attempt.components["trial"]), None if engine is None else str(engine))
        lifts.setdefault(key, 0)
        tried.setdefault(key, 0)
        if int(attempt.components["attempt"]) in numbers:
            lifts[key] += int(attempt.y > 0.0)
            tried[key] += 1
            if transport and engine is None and "lifted" in attempt.components:
                held[key[0]] = held.get(key[0], 0) + int(bool(attempt.components["lifted"]))
    by_index = {t.index: t for t in (store.trials(name) if trials is None else trials)}
    reach, draws = stored_reach(config)
    complete = [index for index, engine in lifts if engine is None
                and tried[index, None] == attempts and index in by_index]
    both = other is not None and all(tried.get((i, other)) == attempts for i in complete)
    results = tuple(CandidateRobustness(
        index, by_index[index].y, lifts[index, None], attempts,
        lifts[index, other] if both else None, attempts if both else 0,
        held.get(index) if transport else None, colliding_links(by_index[index].components),
        reach.get(index), draws if index in reach else 0)
        for index in complete)
    test: CheckTest = "transport" if transport else "lift"
    return RobustnessReport(results, choose_answer(results),
                            str(config.get("perturbation") or ""), test,
                            other if both else None,
                            str(config.get("other_world")) if both else None)


def run_answer(store: RunReader, name: str) -> RunAnswer:
    """The answer of the stored run ``name`` (see the module's docstring).

    Raises
    ------
    graspbo.store.RunNotFoundError
        No run ``name``.
    ValueError
        The run has no trials yet.
    """
    run = store.get_run(name)
    trials = store.trials(name)
    if not trials:
        raise ValueError(f"run {name!r} has no trials yet")
    report = stored_check(store, name, trials)
    note = None
    if report is None and _check_planned(store, run.config, name):
        note = "check not finished"
    return RunAnswer.of(trials, report, note)


def _check_planned(store: RunReader, config: dict[str, Any], name: str) -> bool:
    """Whether the run ``name`` has begun a check, or its config asks for one."""
    try:
        store.get_run(f"{name}/{ROBUSTNESS_RUN}")
        return True
    except RunNotFoundError:
        pass
    return (config.get("kind") == "optimize" and bool(config.get("lift_best", False))
            and int(config.get("robustness_attempts") or 0) > 0)


__all__ = ["AnswerSource", "RunAnswer", "run_answer", "stored_check"]
