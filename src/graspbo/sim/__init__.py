"""PyBullet grasp simulation: the hand, its tactile fingertips, objects and grasp executors.

Only this subpackage imports PyBullet, and only the modules that call it (through
:mod:`graspbo.sim.bullet`, which silences its import banner). Names are imported lazily, so
``import graspbo.sim`` is cheap, does not load PyBullet, and loading one module does not pull in
the others.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "HandSpec": "graspbo.sim.hand.spec",
    "FingerSpec": "graspbo.sim.hand.spec",
    "ClosingLaw": "graspbo.sim.closing",
    "TactileSpec": "graspbo.sim.tactile",
    "PhysicsSettings": "graspbo.sim.world",
    "TableSpec": "graspbo.sim.world",
    "ObjectModel": "graspbo.sim.objects.catalogue",
    "load_object": "graspbo.sim.objects.catalogue",
    "catalogue_names": "graspbo.sim.objects.catalogue",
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
