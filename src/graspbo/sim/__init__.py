"""PyBullet grasp simulation: the hand, its tactile fingertips, objects and grasp executors.

Only this subpackage imports PyBullet. Names are imported lazily, so ``import graspbo.sim`` is
cheap and loading one module does not pull in the others.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any


def _import_pybullet_quietly() -> None:
    """Import pybullet once with stderr silenced: its import prints a build-time banner there,
    which would break one-line error messages and machine-readable output."""
    if "pybullet" in sys.modules:
        return
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 2)
            importlib.import_module("pybullet")
    finally:
        os.dup2(saved, 2)
        os.close(saved)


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
    "GraspExecutor": "graspbo.sim.executor",
    "ClosingSettings": "graspbo.sim.executor",
    "LiftSettings": "graspbo.sim.executor",
    "top_grasp_pose": "graspbo.sim.executor",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'graspbo.sim' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
