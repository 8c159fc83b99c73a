"""A campaign's worlds: their specs, how its runs store them, and the executors reused across
the optimizations of a process (building one costs a few tenths of a second).

A campaign optimizes in ideal worlds (:func:`ideal_world`) or perturbed ones
(:func:`perturbed_world`), both :class:`graspbo.world.WorldSpec`; its runs store them as the
flat record campaigns have always stored (:func:`world_record`). A :class:`WorldCache` keeps one
executor per world, built by :func:`graspbo.world.build_world`, and hands out views of it: an
ideal world seeded for the optimization about to use it
(:meth:`graspbo.sim.executor.SimExecutor.reseeded`, the cached executor itself is never
changed). An executor restores its saved state before every evaluation, so a reused world gives
the same outcomes as a fresh one. Worker processes share :func:`process_worlds`.
"""

from __future__ import annotations

import atexit
from typing import TYPE_CHECKING, Any

from graspbo.choices import Mode
from graspbo.executor import Executor
from graspbo.outcome import Sensing
from graspbo.robots import DEFAULT_ROBOT
from graspbo.world import ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec, build_world
from graspbo.world.spec import Engine

if TYPE_CHECKING:
    from graspbo.sim.perturbed import PerturbedExecutor


def ideal_world(obj: str, mode: Mode, sensing: Sensing = "ideal",
                ycb_dir: str | None = None, seed: int = 0,
                engine: Engine = "pybullet", robot: str = DEFAULT_ROBOT) -> WorldSpec:
    """The simulation as it is, of ``obj`` with ``robot``'s hand in ``mode``, in ``engine``."""
    return WorldSpec(ObjectSpec(obj, ycb_dir=ycb_dir), RobotSpec(name=robot, mount=mode),
                     engine=engine, sensing=sensing, seed=seed)


def perturbed_world(obj: str, mode: Mode, perturbation: PerturbationSpec,
                    ycb_dir: str | None = None, seed: int = 0,
                    engine: Engine = "pybullet", robot: str = DEFAULT_ROBOT) -> WorldSpec:
    """The simulation of ``obj`` with ``robot``'s hand in ``mode``, in ``engine``, seen through
    ``perturbation``: sensed through the taxels, with the perturbation's taxel noise, its draws
    seeded by ``seed``."""
    return WorldSpec(ObjectSpec(obj, ycb_dir=ycb_dir), RobotSpec(name=robot, mount=mode),
                     engine=engine, sensing="tactile", taxel_noise=perturbation.taxel_noise,
                     perturbation=perturbation, seed=seed)


def world_record(spec: WorldSpec) -> dict[str, Any]:
    """How a campaign's optimization stores its world (``extra["world"]``): the flat record
    campaigns have always stored (``kind``, ``object``, ``mode``, ``sensing``, ``ycb_dir``,
    ``seed``, ``perturbation``), so stored campaigns resume, with ``engine`` when it is not
    PyBullet and ``robot`` when it is not the CLASH (:data:`graspbo.robots.DEFAULT_ROBOT`); the
    seed of an ideal world is the optimization's own, not stored."""
    perturbed = spec.perturbation is not None
    record = {"kind": "perturbed" if perturbed else "ideal", "object": spec.object.source,
              "mode": spec.robot.mount, "sensing": spec.sensing, "ycb_dir": spec.object.ycb_dir,
              "seed": spec.seed if perturbed else 0,
              "perturbation": spec.perturbation.as_dict() if spec.perturbation else {}}
    if spec.engine != "pybullet":  # the engine is named only where it is not the default
        record["engine"] = spec.engine
    if spec.robot.name != DEFAULT_ROBOT:  # so is the robot
        record["robot"] = spec.robot.name
    return record


def world_from_record(record: dict[str, Any], seed: int = 0) -> WorldSpec:
    """The world of a stored :func:`world_record` (``seed``: an ideal world's).

    Raises
    ------
    ValueError
        Not such a record.
    """
    try:
        engine = record.get("engine", "pybullet")
        robot = record.get("robot", DEFAULT_ROBOT)
        if record["kind"] == "perturbed":
            return perturbed_world(record["object"], record["mode"],
                                   PerturbationSpec.from_dict(record["perturbation"]),
                                   record.get("ycb_dir"), int(record["seed"]), engine, robot)
        return ideal_world(record["object"], record["mode"], record.get("sensing", "ideal"),
                           record.get("ycb_dir"), seed, engine, robot)
    except (KeyError, TypeError) as error:
        raise ValueError(f"not a stored world: {error}") from None


class WorldCache:
    """Executors built on first use (:func:`graspbo.world.build_world`) and kept until
    :meth:`close`."""

    def __init__(self) -> None:
        self._worlds: dict[str, Executor] = {}

    def executor(self, spec: WorldSpec) -> Executor:
        """The executor of ``spec``.

        Ideal PyBullet worlds differing only in their seed share one scene: the executor of
        another seed is a view of the cached one, reseeded; the cached executor is not
        changed.
        """
        if spec.perturbation is not None or spec.engine != "pybullet":
            return self._built(spec)  # one world per seed where no reseeded view exists
        from graspbo.sim.executor import SimExecutor

        executor = self._built(spec.reseeded(0))
        assert isinstance(executor, SimExecutor)
        return executor.reseeded(spec.seed)

    def _built(self, spec: WorldSpec) -> Executor:
        executor = self._worlds.get(spec.key)
        if executor is None:
            executor = build_world(spec)
            self._worlds[spec.key] = executor
        return executor

    def perturbed(self, spec: WorldSpec) -> PerturbedExecutor:
        """The executor of a perturbed world ``spec`` (with its repeated attempts)."""
        from graspbo.sim.perturbed import PerturbedExecutor

        if spec.perturbation is None:
            raise ValueError("not a perturbed world: it has no perturbation")
        executor = self._built(spec)
        assert isinstance(executor, PerturbedExecutor)
        return executor

    def close(self) -> None:
        """Close every cached executor."""
        while self._worlds:
            _key, executor = self._worlds.popitem()
            executor.close()


_PROCESS_WORLDS: WorldCache | None = None


def process_worlds() -> WorldCache:
    """The world cache of this process (created on first use, closed at exit)."""
    global _PROCESS_WORLDS
    if _PROCESS_WORLDS is None:
        _PROCESS_WORLDS = WorldCache()
        atexit.register(_PROCESS_WORLDS.close)
    return _PROCESS_WORLDS


__all__ = [
    "WorldCache",
    "ideal_world",
    "perturbed_world",
    "process_worlds",
    "world_from_record",
    "world_record",
]
