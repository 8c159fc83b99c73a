"""The magnitudes of the sim-to-real gap, as data: what a perturbed world changes and by how much.

:class:`PerturbationSpec` is part of a world's description (:class:`graspbo.world.WorldSpec`);
what each magnitude does to an execution is :mod:`graspbo.sim.perturbed`'s (the PyBullet
world's implementation of it). Pure data: no simulator is imported here.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class PerturbationSpec:
    """Magnitudes of the sim-to-real gap (estimates for a tendon-driven hand; all parameters).

    Parameters
    ----------
    taxel_noise : float
        Gaussian noise per taxel axis, newtons, default 0.05 (five times the simulation's sensor
        model; magnetic taxels drift and couple between axes).
    friction_scale : tuple of float
        Range ``(low, high)`` of the factor on the object's nominal friction coefficient, drawn
        uniformly per execution, default (0.5, 1.0): real surfaces are often slipperier than the
        rubber-on-object value the simulation assumes.
    position_error : float
        Standard deviation of the object's horizontal position error per axis, metres,
        default 0.005 (a single-view depth estimate of a bounding box).
    yaw_error : float
        Standard deviation of the object's yaw error, radians, default 0.05 (about 3 degrees).
    joint_error : float
        Standard deviation of each finger joint's angle error, radians, default 0.05.
    stiffness_scale : tuple of float
        Range ``(low, high)`` of the factor on the commanded finger stiffness, drawn uniformly
        per execution, default (0.7, 1.3).
    """

    taxel_noise: float = 0.05
    friction_scale: tuple[float, float] = (0.5, 1.0)
    position_error: float = 0.005
    yaw_error: float = 0.05
    joint_error: float = 0.05
    stiffness_scale: tuple[float, float] = (0.7, 1.3)

    def __post_init__(self) -> None:
        for name in ("taxel_noise", "position_error", "yaw_error", "joint_error"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"PerturbationSpec.{name} must be finite and >= 0, got {value}")
        for name in ("friction_scale", "stiffness_scale"):
            low, high = (float(v) for v in getattr(self, name))
            if not (0.0 < low <= high and math.isfinite(high)):
                raise ValueError(
                    f"PerturbationSpec.{name} must be a range (low, high) with 0 < low <= high, "
                    f"got {getattr(self, name)}"
                )
            object.__setattr__(self, name, (low, high))

    @classmethod
    def none(cls) -> PerturbationSpec:
        """No perturbation at all (ideal taxels, nominal friction, exact poses and joints)."""
        return cls(taxel_noise=0.0, friction_scale=(1.0, 1.0), position_error=0.0,
                   yaw_error=0.0, joint_error=0.0, stiffness_scale=(1.0, 1.0))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the fields."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PerturbationSpec:
        """Rebuild from :meth:`as_dict`."""
        values = dict(data)
        for name in ("friction_scale", "stiffness_scale"):
            if name in values:
                values[name] = tuple(values[name])
        return cls(**values)


__all__ = ["PerturbationSpec"]
