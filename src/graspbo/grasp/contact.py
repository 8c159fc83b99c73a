"""The contact type shared by every producer (simulator, real robot) and the grasp metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray
from graspbo.validation import finite_array


def _vector3(value: ArrayLike, name: str) -> FloatArray:
    array = finite_array(value, None, f"contact {name}").reshape(-1)
    if array.shape != (3,):
        raise ValueError(f"contact {name} must have 3 components, got shape {np.shape(value)}")
    return array


@dataclass(frozen=True, eq=False)
class Contact:
    """A point contact between a fingertip (or another hand link) and the object.

    Parameters
    ----------
    position : array_like, shape (3,)
        Contact point in the world frame, metres.
    normal : array_like, shape (3,)
        Contact normal pointing into the object. It is normalized here; a zero or
        non-finite vector raises ``ValueError``.
    force : float
        Magnitude of the normal force, newtons, ``>= 0``.
    finger : int or None
        Index of the finger the contact belongs to (``None`` for the palm or unknown).
    link : str or None
        Name of the hand link in contact.
    patch_radius : float
        Effective radius of the contact's patch, metres, ``>= 0``: the contact transmits a
        moment about its normal up to ``mu * patch_radius`` per newton of normal force (a soft
        finger; ``2 a / 3`` for a uniformly pressed disc of radius ``a``). 0 (default): a point
        contact (a hard finger).
    """

    position: FloatArray
    normal: FloatArray
    force: float = 1.0
    finger: int | None = None
    link: str | None = None
    patch_radius: float = 0.0

    def __post_init__(self) -> None:
        position = _vector3(self.position, "position")
        normal = _vector3(self.normal, "normal")
        largest = float(np.max(np.abs(normal)))
        if largest < 1e-12:
            raise ValueError("contact normal must be a non-zero vector")
        # Dividing by the largest component first keeps the norm from overflowing.
        normal = normal / largest
        normal = normal / np.linalg.norm(normal)
        normal.setflags(write=False)
        force = float(self.force)
        if not np.isfinite(force) or force < 0.0:
            raise ValueError(f"contact force must be finite and non-negative, got {self.force}")
        patch_radius = float(self.patch_radius)
        if not np.isfinite(patch_radius) or patch_radius < 0.0:
            raise ValueError(f"contact patch radius must be finite and non-negative, got "
                             f"{self.patch_radius}")
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "force", force)
        object.__setattr__(self, "patch_radius", patch_radius)

    def __repr__(self) -> str:
        p = ", ".join(f"{v:.4f}" for v in self.position)
        n = ", ".join(f"{v:.3f}" for v in self.normal)
        return (
            f"Contact(position=[{p}], normal=[{n}], force={self.force:.3f}, "
            f"finger={self.finger}, link={self.link!r})"
        )
