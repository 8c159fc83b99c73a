"""The other physics engine's perturbed world of a run: where its grasps are checked a second time.

A run's grasps are found in one engine (PyBullet or MuJoCo); the other, an independent model of
the same hand, object and perturbations, is the most honest stand-in for a real robot here. The
robustness check lifts its candidates there too (:func:`graspbo.optimize.robustness.
check_robustness`, its ``other`` argument) and the answer's cross-check lifts the answer there
at fresh placements (:mod:`graspbo.optimize.cross_check`); both build the world named here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from graspbo.outcome import RestPose
from graspbo.sim.objects import ObjectNotFoundError, ObjectPlacementError
from graspbo.world import PerturbationSpec, WorldSpec, build_world
from graspbo.world.spec import ENGINE_NAMES

if TYPE_CHECKING:
    from graspbo.optimize.lift_pool import RepeatedLift

#: How far (m, degrees) the other engine may settle an object from the run's rest unremarked:
#: the engines' resting contacts sink a body by their own fractions of a millimetre.
REST_SHIFT, REST_TURN = 0.005, 5.0
#: Errors that mean the other engine cannot build a world, never that a grasp failed.
BUILD_ERRORS = (ObjectNotFoundError, ObjectPlacementError, ValueError, OSError)


def other_world(world: WorldSpec, rest: RestPose | None = None) -> tuple[WorldSpec, str]:
    """The other engine's perturbed world of ``world`` (its perturbation, else the default
    :class:`~graspbo.world.PerturbationSpec`), and a description of it in words.

    ``rest`` is where the run world's object came to rest (:func:`graspbo.executor.
    object_rest`): the other world's object starts there, so both engines grasp it in the
    same pose; ``None`` places it by ``world``'s own rule (the engines may settle it apart).
    """
    perturbation = world.perturbation or PerturbationSpec()
    if rest is not None:
        world = replace(world, object=replace(world.object, rest=rest))
    if world.engine == "pybullet":
        spec = replace(world, engine="mujoco", perturbation=perturbation)
        return spec, ("free hand, perturbed world" if world.robot.mount == "free"
                      else "arm, perturbed world")
    return replace(world, engine="pybullet", perturbation=perturbation), "perturbed world"


def rest_moved(rest: RestPose, settled: RestPose) -> str | None:
    """How far an object started from ``rest`` settled from it, in words (``"12 degrees
    turned, 4 mm"``), or ``None`` within :data:`REST_SHIFT` and :data:`REST_TURN`: an engine
    whose contacts do not hold the other's rest lets the object topple or roll from it."""
    shift = math.dist(rest[:3], settled[:3])
    cosine = min(abs(sum(a * b for a, b in zip(rest[3:], settled[3:], strict=True))), 1.0)
    turn = math.degrees(2.0 * math.acos(cosine))
    if shift <= REST_SHIFT and turn <= REST_TURN:
        return None
    return f"{turn:.0f} degrees turned, {1000 * shift:.0f} mm"


def build_error_text(error: Exception) -> str:
    """The first line of why a world could not be built."""
    return str(error).splitlines()[0] if str(error) else type(error).__name__


@dataclass
class OtherEngine:
    """The other engine's perturbed world a robustness check lifts its candidates in too.

    Attributes
    ----------
    engine : str
        The other engine (``"mujoco"`` for a PyBullet run, ``"pybullet"`` for a MuJoCo one).
    description : str
        Which world of it, in words (``"free hand, perturbed world"``).
    world : RepeatedLift or None
        The world; ``None`` when it could not be built (``reason`` says why).
    spec : WorldSpec or None
        What rebuilds the world in worker processes; ``None`` when only this process can lift.
    reason : str or None
        Why there is no world.
    """

    engine: str
    description: str
    world: RepeatedLift | None
    spec: WorldSpec | None = None
    reason: str | None = None

    @classmethod
    def of(cls, world: WorldSpec, rest: RestPose | None = None) -> OtherEngine:
        """Build the other engine's perturbed world of the run world ``world``, its object
        starting from the run's ``rest`` pose (:func:`other_world`); a world it cannot build
        comes back without one, with the reason."""
        from graspbo.sim.perturbed import PerturbedExecutor

        engine = "mujoco" if world.engine == "pybullet" else "pybullet"
        try:
            spec, description = other_world(world, rest)
            built = build_world(spec)
        except BUILD_ERRORS as error:
            return cls(engine, "perturbed world", None, None, build_error_text(error))
        assert isinstance(built, PerturbedExecutor)  # built from a perturbed spec
        if rest is not None:
            moved = rest_moved(rest, built.object_rest)
            if moved is not None:
                description += (f", the object resting {moved} off its "
                                f"{ENGINE_NAMES[world.engine]} rest")
        return cls(spec.engine, description, built, spec)

    @property
    def label(self) -> str:
        """``"MuJoCo (free hand, perturbed world)"``."""
        return f"{ENGINE_NAMES.get(self.engine, self.engine)} ({self.description})"

    def close(self) -> None:
        """Close the world (its engine's client)."""
        close = getattr(self.world, "close", None)
        if close is not None:
            close()

    def __enter__(self) -> OtherEngine:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


__all__ = ["BUILD_ERRORS", "ENGINE_NAMES", "OtherEngine", "build_error_text", "other_world",
           "rest_moved"]
