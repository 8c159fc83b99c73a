"""Worlds as data and the one factory that builds them.

:class:`WorldSpec` (with :class:`ObjectSpec`, :class:`RobotSpec` and
:class:`PerturbationSpec`) describes a simulated world and is stored with every run;
:func:`build_world` turns one into an executor. The specs are pure data, importable without
a simulator; the factory imports the engine when it builds.
"""

from graspbo.world.build import build_world, perturbed_view
from graspbo.world.perturbation import PerturbationSpec
from graspbo.world.spec import (
    ENGINES,
    Engine,
    ObjectSpec,
    RobotSpec,
    WorldSpec,
)

__all__ = [
    "ENGINES",
    "Engine",
    "ObjectSpec",
    "PerturbationSpec",
    "RobotSpec",
    "WorldSpec",
    "build_world",
    "perturbed_view",
]
