"""What the perturbed world needs of a simulation executor, in any engine.

:class:`graspbo.sim.perturbed.PerturbedExecutor` changes the world it wraps through these
methods only: the object's friction, the finger joint axes (its measurement model), and the
executor contract with the object's torque scale and the hand spec. PyBullet's
:class:`graspbo.sim.executor.SimExecutor` and MuJoCo's
:class:`graspbo.engines.mujoco.executor.MujocoExecutor` both have them.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from graspbo.executor import Executor, Renders, SurfaceQueries
from graspbo.outcome import RestPose
from graspbo.sim.hand.model import HandModel


class PerturbableScene(Protocol):
    """The scene methods the perturbed world calls."""

    @property
    def nominal_friction(self) -> float:
        """The object's lateral friction coefficient as built."""

    def set_friction(self, coefficient: float) -> None:
        """Set the object's lateral friction coefficient (kept until set again)."""

    def finger_joint_axes(self) -> dict[int, np.ndarray]:
        """World unit axis of every finger joint now, by the hand spec's joint index."""


@runtime_checkable
class PerturbableExecutor(Executor, SurfaceQueries, Renders, Protocol):
    """A simulation executor whose scene the perturbed world can change."""

    @property
    def scene(self) -> PerturbableScene:
        """The simulated scene."""

    @property
    def hand_spec(self) -> HandModel:
        """The simulated hand."""

    @property
    def torque_scale(self) -> float:
        """The object's maximum radius, metres."""

    @property
    def object_rest(self) -> RestPose:
        """Where the settled object rests (its centre of mass and base frame orientation)."""


__all__ = ["PerturbableExecutor", "PerturbableScene"]
