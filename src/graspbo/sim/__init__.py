"""PyBullet grasp simulation: the hand, its tactile fingertips, objects and grasp executors.

Only this subpackage imports PyBullet. Names are imported lazily, so ``import graspbo.sim`` is
cheap and loading one module does not pull in the others.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

from graspbo.sim.console import redirect_fd


def _import_pybullet_quietly() -> None:
    """Import pybullet once with stderr silenced: its import prints a build-time banner there."""
    if "pybullet" not in sys.modules:
        with redirect_fd(2):
            importlib.import_module("pybullet")


_import_pybullet_quietly()

_EXPORTS = {
    "HandSpec": "graspbo.sim.hand",
    "FingerSpec": "graspbo.sim.hand",
    "ClosingLaw": "graspbo.sim.closing",
    "TactileSpec": "graspbo.sim.tactile",
    "PhysicsSettings": "graspbo.sim.world",
    "TableSpec": "graspbo.sim.world",
    "ObjectModel": "graspbo.sim.objects",
    "load_object": "graspbo.sim.objects",
    "catalogue_names": "graspbo.sim.objects",
    "SimExecutor": "graspbo.sim.executor",
    "Scene": "graspbo.sim.scene",
    "FreeMount": "graspbo.sim.mounts",
    "ArmMount": "graspbo.sim.mounts",
    "ClosingSettings": "graspbo.sim.closing",
    "LiftSettings": "graspbo.sim.lift",
    "top_grasp_pose": "graspbo.sim.executor",
    "PerturbationSpec": "graspbo.sim.perturbed",
    "PerturbedExecutor": "graspbo.sim.perturbed",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'graspbo.sim' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
