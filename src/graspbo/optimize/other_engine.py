"""The other physics engine's perturbed world of a run: where its grasps are checked a second time.

A run's grasps are found in one engine (PyBullet or MuJoCo); the other, an independent model of
the same hand, object and perturbations, is the most honest stand-in for a real robot here. The
robustness check lifts its candidates there too (:func:`graspbo.optimize.robustness.
check_robustness`, its ``other`` argument) and the answer's cross-check lifts the answer there
at fresh placements (:mod:`graspbo.optimize.cross_check`); both build the world named here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from graspbo.sim.objects import ObjectNotFoundError, ObjectPlacementError
from graspbo.world import PerturbationSpec, WorldSpec, build_world
from graspbo.world.spec import ENGINE_NAMES

if TYPE_CHECKING:
    from graspbo.optimize.lift_pool import RepeatedLift

#: Errors that mean the other engine cannot build a world, never that a grasp failed.
BUILD_ERRORS = (ObjectNotFoundError, ObjectPlacementError, ValueError, OSError)


def other_world(world: WorldSpec) -> tuple[WorldSpec, str]:
    """The other engine's perturbed world of ``world`` (its perturbation, else the default
    :class:`~graspbo.world.PerturbationSpec`), and a description of it in words."""
    perturbation = world.perturbation or PerturbationSpec()
    if world.engine == "pybullet":
        spec = replace(world, engine="mujoco", perturbation=perturbation)
        return spec, ("free hand, perturbed world" if world.robot.mount == "free"
                      else "arm, perturbed world")
    return replace(world, engine="pybullet", perturbation=perturbation), "perturbed world"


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
    def of(cls, world: WorldSpec) -> OtherEngine:
        """Build the other engine's perturbed world of the run world ``world``; a world it
        cannot build comes back without one, with the reason."""
        from graspbo.sim.perturbed import PerturbedExecutor

        engine = "mujoco" if world.engine == "pybullet" else "pybullet"
        try:
            spec, description = other_world(world)
            built = build_world(spec)
        except BUILD_ERRORS as error:
            return cls(engine, "perturbed world", None, None, build_error_text(error))
        assert isinstance(built, PerturbedExecutor)  # built from a perturbed spec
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


__all__ = ["BUILD_ERRORS", "ENGINE_NAMES", "OtherEngine", "build_error_text", "other_world"]
