"""The robustness check of a run's answer: its best grasps lifted again under perturbations.

Plain EI returns the best single observation, however narrow its peak. After the budget, the
few best distinct force-closure trials are each lift-tested ``attempts`` times in a perturbed
world (in simulation: :class:`graspbo.sim.perturbed.PerturbedExecutor`, a fresh object
placement, friction and finger error per attempt; on a robot: plain repeats), and the answer is
the candidate that lifts most often (ties: the higher y). Every attempt is stored as a trial of
the child run ``<run>/robustness`` (``y`` 1 for a lift, 0 otherwise), so an interrupted check
resumes where it stopped and ``graspbo runs show`` lists it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from scipy import stats

from graspbo.bo.acq_optimizer import max_norm_gaps
from graspbo.choices import CheckTest
from graspbo.executor import Executor
from graspbo.objective import records_force_closure
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize.lift_pool import LiftJob, TestResult, shared_lifts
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


class RepeatedLift(Protocol):
    """Lift (and transport) tests that differ from attempt to attempt (a perturbed world, a
    real robot)."""

    def lift(self, pose: GraspPose, *, attempt: int = 0) -> LiftResult: ...

    def transport(self, pose: GraspPose, *, attempt: int = 0) -> TransportResult: ...


def lift_rate_interval(lifts: int, attempts: int,
                       level: float = INTERVAL_LEVEL) -> tuple[float, float]:
    """Clopper-Pearson (exact) interval of a lift rate from ``lifts`` of ``attempts``.

    Exact rather than asymptotic because a check makes a handful of attempts: 5 of 5 says the
    rate is above 0.48 at 95 %, not that it is 1.
    """
    interval = stats.binomtest(lifts, attempts).proportion_ci(level, method="exact")
    return float(interval.low), float(interval.high)


@dataclass(frozen=True)
class CandidateRobustness:
    """How one candidate grasp fared: its trial, its y, lifts of attempts."""

    trial: int
    y: float
    lifts: int
    attempts: int

    @property
    def interval(self) -> tuple[float, float]:
        """The 95 % interval of its lift rate (:func:`lift_rate_interval`)."""
        return lift_rate_interval(self.lifts, self.attempts)

    def text(self, test: CheckTest = "lift") -> str:
        """``"lifts 4 of 5 (lift rate 28-99 % at 95 %)"``, or for the transport test
        ``"carried 4 of 5 (carry rate 28-99 % at 95 %)"``."""
        low, high = self.interval
        verb, rate = ("carried", "carry") if test == "transport" else ("lifts", "lift")
        return (f"{verb} {self.lifts} of {self.attempts} ({rate} rate {100 * low:.0f}-"
                f"{100 * high:.0f} % at {100 * INTERVAL_LEVEL:.0f} %)")


@dataclass(frozen=True)
class RobustnessReport:
    """The robustness check of a run: every candidate and the chosen answer."""

    candidates: tuple[CandidateRobustness, ...]
    answer: CandidateRobustness | None
    perturbation: str
    test: CheckTest = "lift"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (the run summary's ``robustness``)."""
        def one(c: CandidateRobustness) -> dict[str, Any]:
            return {"trial": c.trial, "y": c.y, "lifts": c.lifts, "attempts": c.attempts,
                    "lift_rate_interval": list(c.interval)}

        return {
            "perturbation": self.perturbation,
            "test": self.test,
            "candidates": [one(c) for c in self.candidates],
            "answer": None if self.answer is None else one(self.answer),
            "summary": self.summary(),
        }

    @property
    def answer_always_lifts(self) -> bool:
        """Whether there is an answer and it lifted in every attempt."""
        return self.answer is not None and self.answer.lifts == self.answer.attempts

    def summary(self) -> str:
        """One line: ``"trial #12 lifts 4 of 5 (lift rate 28-99 % at 95 %) under ..."`` for
        the answer."""
        if self.answer is None:
            return "no force-closure grasp to check"
        return (f"trial #{self.answer.trial} {self.answer.text(self.test)} under "
                f"{self.perturbation}")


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


def candidates(problem: GraspProblem, trials: list[TrialRecord], count: int,
               first: int | None = None) -> list[TrialRecord]:
    """The ``count`` best distinct force-closure trials: collision-free ones (``n_j = 0``, a
    pose the hand can be brought to without pushing into the object) first, each group by y;
    the trial of index ``first`` (the unscented incumbent) ahead of all when it closes. Two
    trials within :data:`DISTINCT_RADIUS` of each other (max-norm in the unit cube, the roll
    the short way round) are the same grasp."""
    space = problem.pose_space.space
    periodic = np.isin(np.arange(space.dim), problem.pose_space.periodic)
    ranked = sorted((t for t in trials if records_force_closure(t.components) and t.pose),
                    key=lambda t: (t.index != first,
                                   (t.components.get("n_j") or 0) > 0, -t.y, t.index))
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


#: Progress of a check: called with the attempts done and planned, before the first attempt
#: and after each one.
CheckProgress = Callable[[int, int], None]


def check_robustness(problem: GraspProblem, store: RunStore, run: str,
                     trials: list[TrialRecord], *, count: int, attempts: int,
                     first: int | None = None, first_attempt: int = 1,
                     on_attempt: CheckProgress | None = None,
                     finish: bool = True, include: Sequence[int] = (),
                     workers: int = 1, test: CheckTest = "lift") -> RobustnessReport:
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
        Progress: called with the attempts done and planned before the first attempt (``0``,
        and ``0`` planned when nothing closed) and after every attempt, stored ones included.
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
    """
    workers = checked_workers(workers)
    world, description = perturbed_world(problem)
    chosen = candidates(problem, trials, count, first)
    by_index = {t.index: t for t in trials}
    chosen += [by_index[i] for i in dict.fromkeys(include)
               if i in by_index and all(t.index != i for t in chosen)]
    name = f"{run}/{ROBUSTNESS_RUN}"
    payload = {"kind": ROBUSTNESS_RUN, "run": run, "candidates": [t.index for t in chosen],
               "attempts": attempts, "perturbation": description, "test": test}
    if first_attempt != 1:
        payload["first_attempt"] = first_attempt
    store.ensure_run(name, payload, problem.config.seed)
    done = {(int(t.components["trial"]), int(t.components["attempt"])): t
            for t in store.trials(name)}
    results: list[CandidateRobustness] = []
    planned = len(chosen) * attempts
    numbers = range(first_attempt, first_attempt + attempts)
    lifted = _lifts(problem, world, [(t, attempt) for t in chosen for attempt in numbers
                                     if (t.index, attempt) not in done], workers, test)
    if on_attempt is not None:
        on_attempt(0, planned)
    for trial in chosen:
        lifts = 0
        for attempt in numbers:
            record = done.get((trial.index, attempt))
            if record is None:
                result, seconds = next(lifted)
                record = store.append_trial(name, TrialRecord(
                    index=len(done), phase="init", x=trial.x,
                    y=1.0 if result.success else 0.0,
                    components={"trial": trial.index, "attempt": attempt,
                                "success": result.success, "reason": result.reason,
                                **attempt_figures(result)},
                    pose=trial.pose, failure=result.reason,
                    timings={"simulation": seconds},
                ))
                done[(trial.index, attempt)] = record
            lifts += int(record.y > 0.0)
            if on_attempt is not None:
                on_attempt(len(results) * attempts + attempt - first_attempt + 1, planned)
        results.append(CandidateRobustness(trial.index, trial.y, lifts, attempts))
    if finish:
        store.finish_run(name)
    answer = max(results, key=lambda c: (c.lifts, c.y)) if results else None
    return RobustnessReport(tuple(results), answer, description, test)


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


def _lifts(problem: GraspProblem, world: RepeatedLift,
           jobs: list[tuple[TrialRecord, int]], workers: int, test: CheckTest = "lift"
           ) -> Iterator[tuple[TestResult, float]]:
    """The lift (or transport, ``test``) of every ``(trial, attempt)`` job and its seconds, in
    order: in ``workers`` processes, this one included, when the problem can be rebuilt in the
    others, else here."""
    def lift_here(job: LiftJob) -> tuple[TestResult, float]:
        pose, attempt = job
        start = time.perf_counter()
        grasp = pose_from_dict(pose)
        result: TestResult = (world.transport(grasp, attempt=attempt) if test == "transport"
                              else world.lift(grasp, attempt=attempt))
        return result, time.perf_counter() - start

    lifts = [(_pose(trial), attempt) for trial, attempt in jobs]
    spec = None if workers == 1 else check_world(problem)
    if spec is None:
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
    "ROBUSTNESS_RUN",
    "CandidateRobustness",
    "CheckProgress",
    "RobustnessReport",
    "attempt_figures",
    "candidates",
    "check_robustness",
    "check_world",
    "describe_perturbation",
    "lift_rate_interval",
    "perturbed_world",
]
