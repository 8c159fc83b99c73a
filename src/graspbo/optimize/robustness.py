"""The robustness check of a run's answer: its best grasps lifted again under perturbations.

Plain EI returns the best single observation, however narrow its peak. After the budget, the
few best distinct force-closure trials (and, when fewer close the hand, the best that touch the
object) are each lift-tested ``attempts`` times in a perturbed world (in simulation:
:class:`graspbo.sim.perturbed.PerturbedExecutor`, a fresh object placement, friction and finger
error per attempt; on a robot: plain repeats), and the answer is the candidate that lifts most
often (ties: the one the robot can still be brought to at more of :data:`REACH_DRAWS` further
perturbed placements, counted by the cheap feasibility check alone, nothing executed; then the
higher y), a candidate that starts clear of the object ahead of any that starts with hand links
in it (``n_j > 0``: a simulator pushes such an overlap apart, a hand cannot be brought there). A
gated search's best grasps lie on the edge of what the check accepts (the arm at the end of its
reach, the palm just clear of the bench), so a few millimetres of placement error put some of
them out of reach. Given the other physics engine's perturbed world
(:class:`graspbo.optimize.other_engine.OtherEngine`, the default of ``graspbo optimize``), the
check lifts every candidate there too, at the same attempt numbers, and the answer is the
candidate with the most lifts in both worlds together (ties: the more lifts in the run's own
engine, then the reach, then the higher y): a grasp that holds in two independent models of the
hand and object, not in the one it was found in only. Every attempt is stored as a trial of the
child run ``<run>/robustness`` (``y`` 1 for a lift, 0 otherwise; the other engine's carry its
name as their ``engine`` component), so an interrupted check resumes where it stopped and
``graspbo runs show`` lists it; the reach counts are kept in its config.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy import stats

from graspbo.bo.acq_optimizer import max_norm_gaps
from graspbo.choices import CheckTest
from graspbo.executor import Executor
from graspbo.objective import records_force_closure
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.lift_pool import (
    LiftJob,
    RepeatedLift,
    TestResult,
    attempt_test,
    shared_lifts,
)
from graspbo.optimize.other_engine import ENGINE_NAMES, OtherEngine
from graspbo.optimize.problem import GraspProblem
from graspbo.outcome import GraspPose, LiftResult, TransportResult
from graspbo.store import RunStore, TrialRecord
from graspbo.workers import checked_workers
from graspbo.world import PerturbationSpec, WorldSpec

#: Suffix of the child run holding a run's robustness check.
ROBUSTNESS_RUN = "robustness"
#: Candidates closer than this in the unit cube (max-norm) count as the same grasp.
DISTINCT_RADIUS = 0.02
#: Confidence level of the lift-rate intervals the check reports.
INTERVAL_LEVEL = 0.95
#: Perturbed placements at which a candidate's reach is counted: enough to tell 90 % from 100 %
#: (40 checks of an arm pose cost about 0.3 s), none of them a placement a lift sees.
REACH_DRAWS = 40
#: The first of them: past every attempt a check, its cross-check or a benchmark lifts at.
REACH_FIRST_ATTEMPT = 1001


def lift_rate_interval(lifts: int, attempts: int,
                       level: float = INTERVAL_LEVEL) -> tuple[float, float]:
    """Clopper-Pearson (exact) interval of a lift rate from ``lifts`` of ``attempts``.

    Exact rather than asymptotic because a check makes a handful of attempts: 5 of 5 says the
    rate is above 0.48 at 95 %, not that it is 1.
    """
    interval = stats.binomtest(lifts, attempts).proportion_ci(level, method="exact")
    return float(interval.low), float(interval.high)


def test_words(test: str | None) -> tuple[str, str]:
    """How a count of ``test``'s successes reads: ``("carried", "carry")`` for the transport
    test, ``("lifts", "lift")`` for the lift test (and a record that names none)."""
    return ("carried", "carry") if test == "transport" else ("lifts", "lift")


@runtime_checkable
class CountsReach(Protocol):
    """A perturbed world that can say, without executing, at how many placements a pose is
    still feasible (:meth:`graspbo.sim.perturbed.PerturbedExecutor.reachable`)."""

    def reachable(self, pose: GraspPose, attempts: Sequence[int]) -> int: ...


@dataclass(frozen=True)
class CandidateRobustness:
    """How one candidate grasp fared: its trial, its y, lifts of attempts, and its lifts of
    attempts in the other engine's world (``other_lifts`` ``None`` when none were made).

    In a transport check ``lifts`` counts the attempts whose object was carried, and ``held``
    those whose lift held, carried or not (``None`` in a lift check, and in a transport check
    stored before the lifts were recorded). ``colliding_links`` is its trial's ``n_j``, the
    hand links in the object at the pose before closing. ``reached`` counts the placements of
    ``reach_draws`` at which the feasibility check accepts the pose (``None`` where the world
    cannot count them: a robot's plain repeats).
    """

    trial: int
    y: float
    lifts: int
    attempts: int
    other_lifts: int | None = None
    other_attempts: int = 0
    held: int | None = None
    colliding_links: int = 0
    reached: int | None = None
    reach_draws: int = 0

    @property
    def clear(self) -> bool:
        """Whether the pose starts clear of the object (no hand link in it): a pose the hand
        can be brought to without pushing into the object."""
        return self.colliding_links == 0

    @property
    def interval(self) -> tuple[float, float]:
        """The 95 % interval of its lift rate (:func:`lift_rate_interval`)."""
        return lift_rate_interval(self.lifts, self.attempts)

    @property
    def other_interval(self) -> tuple[float, float] | None:
        """The 95 % interval of its lift rate in the other engine (``None`` without lifts)."""
        if self.other_lifts is None or self.other_attempts == 0:
            return None
        return lift_rate_interval(self.other_lifts, self.other_attempts)

    @property
    def rank(self) -> tuple[bool, int, int, int, int, float]:
        """What the answer maximizes: a start clear of the object, then the lifts in both
        worlds, then the run engine's, then (in a transport check, among grasps carried as
        often) the lifts that held, then the placements it is reached at, then y."""
        return (self.clear, self.lifts + (self.other_lifts or 0), self.lifts,
                self.lifts if self.held is None else self.held, self.reached or 0, self.y)

    def text(self, test: CheckTest = "lift", other_engine: str | None = None, *,
             start: bool = True) -> str:
        """``"lifts 4 of 5 (lift rate 28-99 % at 95 %)"``, or for the transport test
        ``"carried 4 of 5 (carry rate 28-99 % at 95 %)"``; with the other engine's lifts and
        its name ``other_engine``, ``"...; 5 of 5 in MuJoCo"`` after it; then, for a pose that
        starts inside the object and unless ``start`` is false, :func:`start_words`; a pose
        the check rejects at some further placements says at how many it is reached."""
        low, high = self.interval
        verb, rate = test_words(test)
        text = (f"{verb} {self.lifts} of {self.attempts} ({rate} rate {100 * low:.0f}-"
                f"{100 * high:.0f} % at {100 * INTERVAL_LEVEL:.0f} %)")
        if self.held is not None and self.held != self.lifts:
            text += f", its lift held in {self.held}"
        if self.other_lifts is not None and other_engine is not None:
            text += (f"; {self.other_lifts} of {self.other_attempts} in "
                     f"{ENGINE_NAMES.get(other_engine, other_engine)}")
        reach = reach_words(self.reached, self.reach_draws)
        if reach:
            text += f"; {reach}"
        if start and not self.clear:
            text += f"; {start_words(self.colliding_links)}"
        return text


def reach_words(reached: int | None, draws: int | None) -> str | None:
    """``"reached at 31 of 40 other placements"`` for a pose the feasibility check rejects at
    some of the placements its reach was counted at; ``None`` when reached at all of them or
    not counted."""
    if reached is None or not draws or reached >= draws:
        return None
    return f"reached at {reached} of {draws} other placements"


def start_words(colliding_links: int) -> str:
    """``"starts with 2 hand links in the object"``: how a pose with ``n_j > 0`` begins."""
    links = "link" if colliding_links == 1 else "links"
    return f"starts with {colliding_links} hand {links} in the object"


def choose_answer(results: Sequence[CandidateRobustness]) -> CandidateRobustness | None:
    """The check's answer among ``results``: the first of the highest
    :attr:`~CandidateRobustness.rank` (``None`` without candidates)."""
    return max(results, key=lambda c: c.rank) if results else None


@dataclass(frozen=True)
class RobustnessReport:
    """The robustness check of a run: every candidate and the chosen answer."""

    candidates: tuple[CandidateRobustness, ...]
    answer: CandidateRobustness | None
    perturbation: str
    test: CheckTest = "lift"
    #: The other engine the candidates were lifted in too, and which world of it; ``None``
    #: when they were not.
    other_engine: str | None = None
    other_world: str | None = None
    #: Why a check asked to lift in the other engine did not (a note the store does not
    #: keep, so not part of the report's value).
    other_reason: str | None = field(default=None, compare=False)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (the run summary's ``robustness``)."""
        def one(c: CandidateRobustness) -> dict[str, Any]:
            record: dict[str, Any] = {"trial": c.trial, "y": c.y, "lifts": c.lifts,
                                      "attempts": c.attempts,
                                      "lift_rate_interval": list(c.interval)}
            if c.held is not None:
                record["held"] = c.held
            if not c.clear:
                record["colliding_links"] = c.colliding_links
            if c.reached is not None:
                record |= {"reached": c.reached, "reach_draws": c.reach_draws}
            other = c.other_interval
            if other is not None:
                record |= {"other_lifts": c.other_lifts, "other_attempts": c.other_attempts,
                           "other_lift_rate_interval": list(other)}
            return record

        return {
            "perturbation": self.perturbation,
            "test": self.test,
            "candidates": [one(c) for c in self.candidates],
            "answer": None if self.answer is None else one(self.answer),
            "other_engine": self.other_engine,
            "other_world": self.other_world,
            "other_reason": self.other_reason,
            "summary": self.summary(),
        }

    @property
    def a_candidate_always_lifts(self) -> bool:
        """Whether some candidate lifted in every attempt in the run's own engine (whatever
        it did in the other): the search found a grasp that holds where it searched."""
        return any(c.lifts == c.attempts for c in self.candidates)

    def summary(self) -> str:
        """One line: ``"trial #12 lifts 4 of 5 (lift rate 28-99 % at 95 %) under ..."`` for
        the answer, with its lifts in the other engine's world when it was lifted there and, when
        its pose starts inside the object, :func:`start_words`."""
        if self.answer is None:
            return NOTHING_TO_CHECK
        text = (f"trial #{self.answer.trial} {self.answer.text(self.test, start=False)} "
                f"under {self.perturbation}")
        if self.answer.other_lifts is not None and self.other_engine is not None:
            name = ENGINE_NAMES.get(self.other_engine, self.other_engine)
            text += (f"; {self.answer.other_lifts} of {self.answer.other_attempts} in "
                     f"{name} ({self.other_world})")
        elif self.other_reason is not None:
            text += f"; not lifted in the other engine: {self.other_reason}"
        if not self.answer.clear:  # no candidate started clear of the object
            text += f"; {start_words(self.answer.colliding_links)}"
        return text


class _Repeats:
    """A robot (or any executor) whose repeated lifts are its own real variation."""

    def __init__(self, executor: Executor) -> None:
        self.executor = executor

    def lift(self, pose: GraspPose, *, attempt: int = 0) -> LiftResult:
        return self.executor.lift(pose)

    def transport(self, pose: GraspPose, *, attempt: int = 0) -> TransportResult:
        carry = getattr(self.executor, "transport", None)
        if carry is None:
            return TransportResult(False, 0.0, 0.0, "no transport test")
        result: TransportResult = carry(pose)
        return result


def perturbed_world(problem: GraspProblem) -> tuple[RepeatedLift, str]:
    """The world the check lifts in, and a description of its perturbations: the perturbed
    world itself when the run optimized in one, a perturbed view of a simulated world of
    either engine (sharing its scene), plain repeats on any other executor (a robot)."""
    from graspbo.sim.perturbable import PerturbableExecutor
    from graspbo.sim.perturbed import PerturbedExecutor
    from graspbo.world import perturbed_view

    executor = problem.executor
    if isinstance(executor, PerturbedExecutor):
        return executor, describe_perturbation(executor.spec, executor.hand_spec.joint_error_scale)
    if not isinstance(executor, PerturbableExecutor):
        return _Repeats(executor), "repeated execution"
    spec = PerturbationSpec()
    return (perturbed_view(executor, spec, seed=problem.config.seed),
            describe_perturbation(spec, executor.hand_spec.joint_error_scale))


def describe_perturbation(spec: PerturbationSpec, joint_scale: np.ndarray | None = None) -> str:
    """One phrase naming the magnitudes of ``spec``; with the hand's ``joint_scale`` (what one
    radian of joint error is on each joint), a sliding finger's error in millimetres too."""
    low, high = spec.friction_scale
    text = (f"object placement error sd {1e3 * spec.position_error:.0f} mm and "
            f"{np.degrees(spec.yaw_error):.0f} deg, friction x{low:g}-{high:g}, "
            f"finger joint error sd {np.degrees(spec.joint_error):.1f} deg")
    sliding = [] if joint_scale is None else [scale for scale in joint_scale if scale != 1.0]
    if sliding:
        text += f" ({1e3 * spec.joint_error * max(sliding):.1f} mm on a sliding finger)"
    return text


#: Why a run has no check: no trial touched the object.
NOTHING_TO_CHECK = "no grasp touched the object"


def touched(components: dict[str, Any]) -> bool:
    """Whether a trial's components record a grasp of the object: force closure or contacts
    (``n_c > 0``)."""
    return records_force_closure(components) or int(components.get("n_c") or 0) > 0


def candidates(problem: GraspProblem, trials: list[TrialRecord], count: int,
               first: int | None = None) -> list[TrialRecord]:
    """The ``count`` best distinct trials that close the hand, then, when fewer than ``count``
    do, the best that touch the object without closing it: collision-free ones (``n_j = 0``, a
    pose the hand can be brought to without pushing into the object) first within each
    group, each by y; the trial of index ``first`` (the unscented incumbent) ahead of all when
    it closes. Two trials within :data:`DISTINCT_RADIUS` of each other (max-norm in the unit
    cube, the roll the short way round) are the same grasp.

    A grasp the force-closure test rejects may still hold (an object wedged against the palm,
    whose contacts the test does not see, or squeezed along one line): the lifts decide, and
    with fewer than ``count`` closing grasps the check's remaining lifts go to those."""
    space = problem.pose_space.space
    periodic = np.isin(np.arange(space.dim), problem.pose_space.periodic)
    ranked = sorted((t for t in trials if t.pose and touched(t.components)),
                    key=lambda t: (not records_force_closure(t.components),
                                   t.index != first,
                                   colliding_links(t.components) > 0, -t.y, t.index))
    chosen: list[TrialRecord] = []
    units: list[np.ndarray] = []
    for trial in ranked:
        u = space.to_unit(np.asarray(trial.x, dtype=float))
        if units and max_norm_gaps(u[None, :], np.array(units), periodic).min() < DISTINCT_RADIUS:
            continue
        chosen.append(trial)
        units.append(u)
        if len(chosen) == count:
            break
    return chosen


#: Progress of a check: called with the attempts done and planned and the worlds they are made
#: in (1, or 2 when the candidates are lifted in the other engine too), before the first
#: attempt and after each one.
CheckProgress = Callable[[int, int, int], None]


def check_robustness(problem: GraspProblem, store: RunStore, run: str,
                     trials: list[TrialRecord], *, count: int, attempts: int,
                     first: int | None = None, first_attempt: int = 1,
                     on_attempt: CheckProgress | None = None,
                     finish: bool = True, include: Sequence[int] = (),
                     workers: int = 1, test: CheckTest = "lift",
                     other: OtherEngine | None = None) -> RobustnessReport:
    """Lift (or lift and carry) the ``count`` best distinct grasps ``attempts`` times each,
    perturbed.

    Parameters
    ----------
    problem : GraspProblem
        The run's problem (its executor does the lifting).
    store : RunStore
        Where the attempts are stored (child run ``<run>/robustness``).
    run : str
        The optimization run.
    trials : list of TrialRecord
        Its trials.
    count, attempts : int
        Candidates and lift attempts per candidate.
    first : int or None
        A trial to check first (the unscented incumbent of a robust search).
    first_attempt : int
        Number of the first attempt (a perturbed world's placement ``attempt``): start past
        the placements a later test will use, so the check never sees them.
    on_attempt : callable or None
        Progress: called with the attempts done and planned and the worlds lifted in before
        the first attempt (``0``, and ``0`` planned when nothing closed) and after every
        attempt, stored ones included.
    finish : bool
        Mark the child run finished at the end (a caller that may check again says no; a later
        check reuses every stored attempt).
    include : sequence of int
        Trials lifted too, after the candidates, when they are not among them (an earlier
        check's candidates, whose attempts are stored).
    workers : int
        Processes to lift in, this one included (default 1: this one). With more, and a
        problem built from its config, the lifts not yet stored are shared with that many
        less one worker processes, each with its own copy of the world
        (:mod:`graspbo.optimize.lift_pool`); a lift depends only on its pose and attempt, so
        the check's outcome is the same, and they are stored in the same order.
    test : {"lift", "transport"}
        What is made of each attempt: the lift test, or the lift and the transport test
        (:mod:`graspbo.sim.transport`; an attempt counts when the object was carried).
    other : OtherEngine or None
        The other engine's perturbed world: every candidate is lifted (or lifted and
        carried) there too, at the same attempt numbers, after all the attempts in the run's
        own world, and the answer is the candidate with the most successes in both
        (:func:`choose_answer`); a world that could not be built is the report's
        ``other_reason``.
    """
    workers = checked_workers(workers)
    world, description = perturbed_world(problem)
    chosen = candidates(problem, trials, count, first)
    by_index = {t.index: t for t in trials}
    chosen += [by_index[i] for i in dict.fromkeys(include)
               if i in by_index and all(t.index != i for t in chosen)]
    second, other_reason = _second_world(other)
    name = f"{run}/{ROBUSTNESS_RUN}"
    payload: dict[str, Any] = {"kind": ROBUSTNESS_RUN, "run": run,
                               "candidates": [t.index for t in chosen], "attempts": attempts,
                               "perturbation": description, "test": test}
    if first_attempt != 1:
        payload["first_attempt"] = first_attempt
    if second is not None:
        payload |= {"other_engine": second.engine, "other_world": second.description}
    stored, _ = store.ensure_run(name, payload, problem.config.seed)
    if second is not None and stored.config.get("other_engine") != second.engine:
        # a check begun without the other engine ends without it, as its record says
        second, other_reason = None, "the check was begun in the run's engine only"
    known = dict(stored.config.get("reach") or {})
    reach = _reach_counts(world, chosen, known)
    if reach != known:
        store.update_run_config(name, stored.config | {"reach": reach,
                                                        "reach_draws": REACH_DRAWS})
    done = {_attempt_key(t.components): t for t in store.trials(name)}
    numbers = range(first_attempt, first_attempt + attempts)
    worlds: list[tuple[str | None, RepeatedLift, WorldSpec | None]] = [
        (None, world, None if workers == 1 else check_world(problem))]
    if second is not None and second.world is not None:
        worlds.append((second.engine, second.world, second.spec))
    planned = len(chosen) * attempts * len(worlds)
    if on_attempt is not None:
        on_attempt(0, planned, len(worlds))
    lifts: dict[tuple[int, str | None], int] = {}
    held: dict[int, int] = {}
    made = 0
    for engine, where, spec in worlds:
        lifted = _lifts(where, spec, [(t, attempt) for t in chosen for attempt in numbers
                                      if (t.index, attempt, engine) not in done], workers, test)
        for trial in chosen:
            lifts[trial.index, engine] = 0
            for attempt in numbers:
                record = done.get((trial.index, attempt, engine))
                if record is None:
                    result, seconds = next(lifted)
                    components = {"trial": trial.index, "attempt": attempt,
                                  "success": result.success, "reason": result.reason,
                                  **attempt_figures(result)}
                    if isinstance(result, TransportResult):
                        components["lifted"] = result.lifted
                    if engine is not None:
                        components["engine"] = engine
                    record = store.append_trial(name, TrialRecord(
                        index=len(done), phase="init", x=trial.x,
                        y=1.0 if result.success else 0.0, components=components,
                        pose=trial.pose, failure=result.reason,
                        timings={"simulation": seconds},
                    ))
                    done[(trial.index, attempt, engine)] = record
                lifts[trial.index, engine] += int(record.y > 0.0)
                if test == "transport" and engine is None and "lifted" in record.components:
                    held[trial.index] = (held.get(trial.index, 0)
                                         + int(bool(record.components["lifted"])))
                made += 1
                if on_attempt is not None:
                    on_attempt(made, planned, len(worlds))
    if finish:
        store.finish_run(name)
    other_engine = None if len(worlds) == 1 else worlds[1][0]
    results = tuple(CandidateRobustness(
        t.index, t.y, lifts[t.index, None], attempts,
        None if other_engine is None else lifts[t.index, other_engine],
        0 if other_engine is None else attempts, held.get(t.index),
        colliding_links(t.components), reach.get(str(t.index)),
        REACH_DRAWS if str(t.index) in reach else 0) for t in chosen)
    lifted_in = None if other_engine is None or second is None else second.description
    return RobustnessReport(results, choose_answer(results), description, test,
                            other_engine, lifted_in, other_reason)


def _reach_counts(world: RepeatedLift, chosen: Sequence[TrialRecord],
                  known: dict[str, int]) -> dict[str, int]:
    """The reach counts of the ``chosen`` trials by trial index (a string, as the store keeps
    it): the ``known`` ones as stored, the others counted in ``world`` at the placements
    :data:`REACH_FIRST_ATTEMPT` on (none when the world cannot count them)."""
    if not isinstance(world, CountsReach):
        return known
    placements = range(REACH_FIRST_ATTEMPT, REACH_FIRST_ATTEMPT + REACH_DRAWS)
    counts = dict(known)
    for trial in chosen:
        if str(trial.index) not in counts and trial.pose:
            counts[str(trial.index)] = world.reachable(pose_from_dict(trial.pose), placements)
    return counts


def stored_reach(config: dict[str, Any]) -> tuple[dict[int, int], int]:
    """The reach counts a check's child-run ``config`` keeps, by trial index, and the
    placements they were counted at (``{}`` and 0 for a check that counted none)."""
    counts = {int(index): int(count) for index, count in (config.get("reach") or {}).items()}
    return counts, int(config.get("reach_draws") or 0)


def colliding_links(components: dict[str, Any]) -> int:
    """The ``n_j`` a trial's components record (0 when they record none)."""
    return int(components.get("n_j") or 0)


def _second_world(other: OtherEngine | None) -> tuple[OtherEngine | None, str | None]:
    """The other engine's world a check lifts in too (``None``: none), and why not when it
    was asked for and is not used."""
    if other is None:
        return None, None
    if other.world is None:
        return other, other.reason or "its world could not be built"
    return other, None


def _attempt_key(components: dict[str, Any]) -> tuple[int, int, str | None]:
    """A stored attempt's candidate, attempt number and engine (``None``: the run's own)."""
    engine = components.get("engine")
    return (int(components["trial"]), int(components["attempt"]),
            None if engine is None else str(engine))


def attempt_figures(result: TestResult) -> dict[str, float]:
    """What an attempt stores beside its verdict: the lift's rise and slip, and for a
    transport the carry's slip and turn in the palm frame and, when a carry was made, which
    one (its heading in degrees from the stated direction, its wrist sense)."""
    if isinstance(result, TransportResult):
        lift = result.lift
        figures = {"rise": 0.0 if lift is None else lift.rise,
                   "slip": 0.0 if lift is None else lift.slip,
                   "carry_slip": result.slip, "carry_turn": result.turn}
        if result.heading is not None and result.wrist_sense is not None:
            figures |= {"carry_heading_deg": math.degrees(result.heading),
                        "carry_wrist_sense": result.wrist_sense}
        return figures
    return {"rise": result.rise, "slip": result.slip}


def _lifts(world: RepeatedLift, spec: WorldSpec | None,
           jobs: list[tuple[TrialRecord, int]], workers: int, test: CheckTest = "lift"
           ) -> Iterator[tuple[TestResult, float]]:
    """The lift (or transport, ``test``) of every ``(trial, attempt)`` job in ``world`` and
    its seconds, in order: in ``workers`` processes, this one included, when ``spec``
    rebuilds the world in the others, else here."""
    def lift_here(job: LiftJob) -> tuple[TestResult, float]:
        pose, attempt = job
        start = time.perf_counter()
        grasp = pose_from_dict(pose)
        result = attempt_test(world, grasp, attempt, test)
        return result, time.perf_counter() - start

    lifts = [(_pose(trial), attempt) for trial, attempt in jobs]
    if spec is None or workers == 1:
        yield from (lift_here(job) for job in lifts)
        return
    yield from shared_lifts(spec, lifts, workers, lift_here, test)


def check_world(problem: GraspProblem) -> WorldSpec | None:
    """The spec of the world :func:`perturbed_world` lifts in (so other processes can build
    it), or ``None`` when the problem's executor was given rather than built from a spec: the
    problem's perturbed world, else its world (in its own engine) seen through the default
    :class:`~graspbo.world.PerturbationSpec`."""
    world = problem.world
    if world is None:
        return None
    return world if world.perturbation is not None else world.perturbed(PerturbationSpec())


def _pose(trial: TrialRecord) -> dict[str, Any]:
    assert trial.pose is not None  # candidates are trials with a pose
    return trial.pose


__all__ = [
    "REACH_DRAWS",
    "REACH_FIRST_ATTEMPT",
    "ROBUSTNESS_RUN",
    "CandidateRobustness",
    "CheckProgress",
    "CountsReach",
    "RobustnessReport",
    "attempt_figures",
    "candidates",
    "check_robustness",
    "check_world",
    "choose_answer",
    "colliding_links",
    "describe_perturbation",
    "lift_rate_interval",
    "perturbed_world",
    "reach_words",
    "start_words",
    "stored_reach",
    "test_words",
]
