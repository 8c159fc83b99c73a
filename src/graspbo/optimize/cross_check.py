"""The answer checked in the engine it was not found in.

A run's figures are measured in the engine that optimized it; a second, independent physics
engine is the most honest stand-in for a real robot here. :func:`cross_check` lifts the
answer's palm pose ``K`` times in the other engine's perturbed world of the same object (the
run's perturbation, else the default :class:`~graspbo.world.PerturbationSpec`): MuJoCo for a
PyBullet run (the hand free or on the arm, as the run's), PyBullet for a MuJoCo run; a run
whose check carries (``--check transport``) has its answer lifted and carried there. ``K``
is the run's robustness attempts, numbered past the ones its robustness check used, so the
cross-check sees fresh placements. A world the other engine
cannot build is reported as such, never as a failed grasp.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

from graspbo.choices import CheckTest
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.lift_pool import attempt_test
from graspbo.optimize.other_engine import ENGINE_NAMES, OtherEngine
from graspbo.optimize.robustness import INTERVAL_LEVEL, lift_rate_interval, test_words
from graspbo.outcome import INFEASIBLE_REASONS, GraspPose, RestPose

#: Lifts of a cross-check when the run made no robustness check (its attempts are 0).
DEFAULT_ATTEMPTS = 5
#: Number of the robustness check's first attempt (its ``first_attempt``).
CHECK_FIRST_ATTEMPT = 1


@dataclass(frozen=True)
class CrossCheck:
    """The answer's lifts (or carries) in the other engine.

    Attributes
    ----------
    engine : str
        The engine it was lifted in.
    world : str
        Which world of it, in words.
    lifts : int or None
        How many of the attempts held; ``None`` when the world could not be built (``reason``
        says why).
    attempts : int
        Lifts attempted.
    reason : str or None
        Why there was no lift.
    failures : list of str
        The reason of every attempt that did not hold, in attempt order.
    seconds : float
        Wall time of the check, the world's build included.
    test : {"lift", "transport"}
        What each attempt was: a lift, or a lift and a carry (``lifts`` then counts the
        attempts carried).
    """

    engine: str
    world: str
    lifts: int | None
    attempts: int
    reason: str | None
    failures: list[str]
    seconds: float
    test: CheckTest = "lift"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (the run summary's ``cross_check``)."""
        return {"engine": self.engine, "world": self.world, "lifts": self.lifts,
                "attempts": self.attempts, "reason": self.reason,
                "failures": list(self.failures), "seconds": self.seconds, "test": self.test}

    @property
    def interval(self) -> tuple[float, float] | None:
        """The exact 95 % interval of the lift rate (``None`` without lifts)."""
        if self.lifts is None or self.attempts == 0:
            return None
        return lift_rate_interval(self.lifts, self.attempts)

    def text(self) -> str:
        """One line: ``"lifts 3 of 5 in MuJoCo (arm, perturbed world): lift rate 15-95 % at
        95 %; 1 not reached (no_ik 1); dropped 1"`` (``"carried 4 of 5 ...: carry rate ..."``
        for a transport): the attempts that failed by why, those the feasibility check
        rejected (the robot could not be brought to the grasp there) apart from the others."""
        where = f"in {ENGINE_NAMES.get(self.engine, self.engine)} ({self.world})"
        interval = self.interval
        if self.lifts is None or interval is None:
            return f"not made {where}: {self.reason}"
        low, high = interval
        verb, rate = test_words(self.test)
        text = (f"{verb} {self.lifts} of {self.attempts} {where}: {rate} rate "
                f"{100 * low:.0f}-{100 * high:.0f} % at {100 * INTERVAL_LEVEL:.0f} %")
        counts = Counter(self.failures)
        unreached = {why: n for why, n in counts.items() if why in INFEASIBLE_REASONS}
        if unreached:
            text += (f"; {sum(unreached.values())} not reached ("
                     + ", ".join(f"{why} {n}" for why, n in unreached.items()) + ")")
        others = [f"{why} {n}" for why, n in counts.items() if why not in INFEASIBLE_REASONS]
        if others:
            text += "; " + ", ".join(others)
        return text


def cross_check_attempts(config: OptimizeConfig) -> range:
    """The attempt numbers a cross-check of ``config``'s run lifts with: as many as its
    robustness check's (:data:`DEFAULT_ATTEMPTS` without one), past the check's own."""
    count = config.robustness_attempts or DEFAULT_ATTEMPTS
    first = CHECK_FIRST_ATTEMPT + config.robustness_attempts
    return range(first, first + count)


def cross_check(config: OptimizeConfig, pose: GraspPose,
                rest: RestPose | None = None) -> CrossCheck:
    """Lift ``pose`` (a run's answer) in the other engine's perturbed world of ``config``'s
    object, once per attempt of :func:`cross_check_attempts`; lift and carry it when the
    run's check carries (``config.check_test``). The object starts where the run's came to
    rest (``rest``, :func:`~graspbo.optimize.other_engine.other_world`)."""
    attempts = cross_check_attempts(config)
    test = config.check_test
    start = time.perf_counter()
    with OtherEngine.of(config.world, rest) as other:
        if other.world is None:
            return CrossCheck(other.engine, other.description, None, len(attempts),
                              other.reason, [], time.perf_counter() - start, test)
        world = other.world
        results = [attempt_test(world, pose, attempt, test) for attempt in attempts]
    failures = [result.reason or "failed" for result in results if not result.success]
    return CrossCheck(other.engine, other.description, len(results) - len(failures),
                      len(results), None, failures, time.perf_counter() - start, test)


__all__ = ["DEFAULT_ATTEMPTS", "CrossCheck", "cross_check", "cross_check_attempts"]
