"""Simulation worlds reused across the optimizations of a process: building one costs a few
tenths of a second.

A :class:`WorldCache` keeps one executor per world (object, mode, sensing; a perturbed world's
seed and magnitudes) and hands out views of it: an ideal world seeded for the optimization about
to use it (:meth:`graspbo.sim.executor.SimExecutor.reseeded`, the cached executor itself is never
changed). An executor restores its saved state before every evaluation, so a reused world gives
the same outcomes as a fresh one. Worker processes share :func:`process_worlds`.
"""

from __future__ import annotations

import atexit
import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from graspbo.executor import Executor
from graspbo.optimize.config import Mode
from graspbo.outcome import Sensing

if TYPE_CHECKING:
    from graspbo.sim.perturbed import PerturbedExecutor


@dataclass(frozen=True)
class WorldSpec:
    """Which world an optimization (or a lift test) runs in.

    Parameters
    ----------
    kind : {"ideal", "perturbed"}
        The simulation as it is, or seen through the sim-to-real gap.
    object : str
        Catalogue name or path of the object.
    mode : {"free", "arm"}
        Free-floating hand or hand on the arm.
    sensing : {"ideal", "tactile"}
        Contact sensing of an ideal world (a perturbed world always senses through taxels).
    ycb_dir : str or None
        Directory of the YCB models.
    seed : int
        Seed of a perturbed world's draws (unused by an ideal world).
    perturbation : dict
        :meth:`graspbo.sim.perturbed.PerturbationSpec.as_dict` of a perturbed world.
    """

    kind: str
    object: str
    mode: Mode
    sensing: Sensing = "ideal"
    ycb_dir: str | None = None
    seed: int = 0
    perturbation: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in ("ideal", "perturbed"):
            raise ValueError(f"world kind must be 'ideal' or 'perturbed', got {self.kind!r}")
        if self.mode not in ("free", "arm"):
            raise ValueError(f"world mode must be 'free' or 'arm', got {self.mode!r}")
        if self.sensing not in ("ideal", "tactile"):
            raise ValueError(f"world sensing must be 'ideal' or 'tactile', got {self.sensing!r}")

    @property
    def cache_key(self) -> str:
        """Identity of the world within a process."""
        if self.kind == "ideal":
            return json.dumps([self.kind, self.object, self.mode, self.sensing, self.ycb_dir])
        return json.dumps([self.kind, self.object, self.mode, self.ycb_dir, self.seed,
                           self.perturbation], sort_keys=True)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"kind": self.kind, "object": self.object, "mode": self.mode,
                "sensing": self.sensing, "ycb_dir": self.ycb_dir, "seed": self.seed,
                "perturbation": dict(self.perturbation)}


def build_world(spec: WorldSpec, seed: int = 0) -> Executor:
    """A new executor of ``spec`` (``seed``: an ideal world's tactile noise)."""
    if spec.kind == "perturbed":
        from graspbo.sim.perturbed import PerturbationSpec, perturbed_executor

        return perturbed_executor(spec.object, mode=spec.mode, seed=spec.seed,
                                  spec=PerturbationSpec.from_dict(spec.perturbation),
                                  ycb_dir=spec.ycb_dir)
    from graspbo.sim.executor import SimExecutor

    return SimExecutor.build(spec.object, spec.mode, sensing=spec.sensing,
                             ycb_dir=spec.ycb_dir, seed=seed)


class WorldCache:
    """Executors built on first use and kept until :meth:`close`."""

    def __init__(self) -> None:
        self._worlds: dict[str, Executor] = {}

    def executor(self, spec: WorldSpec, *, seed: int | None = None) -> Executor:
        """The executor of ``spec``; ``seed`` seeds an ideal world's tactile noise.

        The cached executor is not changed: a seeded ideal world is a view sharing its scene.
        """
        key = spec.cache_key
        executor = self._worlds.get(key)
        if executor is None:
            executor = build_world(spec)
            self._worlds[key] = executor
        if spec.kind == "ideal" and seed is not None:
            from graspbo.sim.executor import SimExecutor

            assert isinstance(executor, SimExecutor)
            return executor.reseeded(seed)
        return executor

    def perturbed(self, spec: WorldSpec) -> PerturbedExecutor:
        """The executor of a perturbed world ``spec`` (with its repeated attempts)."""
        from graspbo.sim.perturbed import PerturbedExecutor

        if spec.kind != "perturbed":
            raise ValueError(f"not a perturbed world: {spec.kind!r}")
        executor = self.executor(spec)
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


__all__ = ["WorldCache", "WorldSpec", "build_world", "process_worlds"]
