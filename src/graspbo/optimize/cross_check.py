"""The answer checked in the engine it was not found in.

A run's figures are measured in the engine that optimized it; a second, independent physics
engine is the most honest stand-in for a real robot here. :func:`cross_check` lifts the
answer's palm pose in the other engine's world of the same object: MuJoCo for a PyBullet run
(its free hand at the same palm pose, as the arm is not built in MuJoCo yet; the nominal world,
as MuJoCo has no perturbed one yet: one lift, deterministic), PyBullet for a MuJoCo run. A world
the other engine cannot build is reported as such, never as a failed grasp.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

from graspbo.optimize.config import OptimizeConfig
from graspbo.outcome import GraspPose
from graspbo.sim.objects import ObjectNotFoundError, ObjectPlacementError
from graspbo.world import RobotSpec, WorldSpec, build_world

#: What a cross-check's world is called in its report, by engine.
ENGINE_NAMES = {"pybullet": "PyBullet", "mujoco": "MuJoCo"}


@dataclass(frozen=True)
class CrossCheck:
    """The answer's lift in the other engine.

    Attributes
    ----------
    engine : str
        The engine it was lifted in.
    world : str
        Which world of it, in words.
    lifted : bool or None
        Whether it held; ``None`` when the world could not be built (``reason`` says why).
    reason : str or None
        Why it did not hold, or why there was no lift.
    seconds : float
        Wall time of the check, the world's build included.
    """

    engine: str
    world: str
    lifted: bool | None
    reason: str | None
    seconds: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (the run summary's ``cross_check``)."""
        return {"engine": self.engine, "world": self.world, "lifted": self.lifted,
                "reason": self.reason, "seconds": self.seconds}

    def text(self) -> str:
        """One line: ``"lifts in MuJoCo (free hand at the same palm pose, nominal world)"``."""
        where = f"in {ENGINE_NAMES.get(self.engine, self.engine)} ({self.world})"
        if self.lifted is None:
            return f"not made {where}: {self.reason}"
        if self.lifted:
            return f"lifts {where}"
        return f"drops {where}: {self.reason}"


def other_world(world: WorldSpec) -> tuple[WorldSpec, str]:
    """The world of the other engine a cross-check lifts in, and its description."""
    if world.engine == "pybullet":
        free = world.robot.mount == "free"
        spec = replace(world, engine="mujoco", robot=RobotSpec(hand=world.robot.hand),
                       perturbation=None)
        return spec, ("free hand, nominal world" if free
                      else "free hand at the same palm pose, nominal world")
    return replace(world, engine="pybullet"), (
        "nominal world" if world.perturbation is None else "perturbed world")


def cross_check(config: OptimizeConfig, pose: GraspPose) -> CrossCheck:
    """Lift ``pose`` (a run's answer) in the other engine's world of ``config``'s object."""
    spec, description = other_world(config.world)
    start = time.perf_counter()
    try:
        world = build_world(spec)
    except (ObjectNotFoundError, ObjectPlacementError, ValueError, OSError) as error:
        first = str(error).splitlines()[0] if str(error) else type(error).__name__
        return CrossCheck(spec.engine, description, None, first, time.perf_counter() - start)
    try:
        result = world.lift(pose)
    finally:
        world.close()
    return CrossCheck(spec.engine, description, result.success,
                      None if result.success else result.reason, time.perf_counter() - start)


__all__ = ["ENGINE_NAMES", "CrossCheck", "cross_check", "other_world"]
