"""Simulation worlds cached per process: building one costs a few tenths of a second.

Every worker process keeps one executor per (world, object, mode, sensing, seed of the world)
and reuses it across the optimizations it runs. An executor restores its saved state before
every evaluation, so a reused world gives the same outcomes as a fresh one.
"""

from __future__ import annotations

import atexit
import json
from dataclasses import dataclass, field
from typing import Any

from graspbo.optimize import OptimizeConfig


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
    mode: str
    sensing: str = "ideal"
    ycb_dir: str | None = None
    seed: int = 0
    perturbation: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in ("ideal", "perturbed"):
            raise ValueError(f"world kind must be 'ideal' or 'perturbed', got {self.kind!r}")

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


_WORLDS: dict[str, Any] = {}


def _build(spec: WorldSpec) -> Any:
    if spec.kind == "perturbed":
        from graspbo.sim.perturbed import PerturbationSpec, perturbed_executor

        return perturbed_executor(spec.object, mode=spec.mode, seed=spec.seed,
                                  spec=PerturbationSpec.from_dict(spec.perturbation),
                                  ycb_dir=spec.ycb_dir)
    from graspbo.optimize.problem import make_executor

    return make_executor(OptimizeConfig(object=spec.object, mode=spec.mode,  # type: ignore[arg-type]
                                        sensing=spec.sensing,  # type: ignore[arg-type]
                                        ycb_dir=spec.ycb_dir, lift_best=False))


def world(spec: WorldSpec, *, seed: int | None = None) -> Any:
    """This process's executor of ``spec``, built on first use.

    ``seed`` re-seeds an ideal world's sensor noise for the optimization about to use it (an
    executor's noise is a function of its seed and the pose only), so a reused world behaves as
    one built with that seed would.
    """
    key = spec.cache_key
    executor = _WORLDS.get(key)
    if executor is None:
        executor = _build(spec)
        _WORLDS[key] = executor
    if spec.kind == "ideal" and seed is not None and hasattr(executor, "seed"):
        executor.seed = int(seed)
    return executor


def close_worlds() -> None:
    """Close every cached executor of this process."""
    while _WORLDS:
        _key, executor = _WORLDS.popitem()
        executor.close()


atexit.register(close_worlds)
