"""The taxel-to-contact rule shared by the simulated sensor and a real robot's patches.

A fingertip patch of tri-axial taxels reads, per taxel, (x, y) shear and z normal force in the
patch's own frame. Taxels whose normal reading is below the contact threshold (and at least the
smallest positive float, so a zero reading never counts) are inactive. A patch with active
taxels gives one contact at the normal-force-weighted centroid of their centres, with the summed
normal force; the resultant force of the active taxels (shear and normal together) is the force
the object exerts on the patch, so the contact normal is minus the resultant rotated to the
world. For a contact force inside the friction cone that estimate is off the true normal by at
most ``atan(mu)``, where the patch's own normal is off by its tilt against the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbo.arrays import FloatArray


@dataclass(frozen=True)
class PatchForce:
    """What one patch's active taxels measure, in the patch frame.

    Parameters
    ----------
    centroid : ndarray, shape (3,)
        Normal-force-weighted centroid of the active taxels' centres, metres.
    force : float
        Summed normal force of the active taxels, newtons, positive.
    resultant : ndarray, shape (3,)
        Summed readings (x, y shear, z normal) of the active taxels, newtons.
    """

    centroid: FloatArray
    force: float
    resultant: FloatArray


def patch_force(readings: FloatArray, centers: FloatArray, threshold: float) -> PatchForce | None:
    """The centroid, normal force and resultant of a patch's active taxels.

    Parameters
    ----------
    readings : ndarray, shape (rows, cols, 3)
        Readings (x, y shear, z normal), newtons.
    centers : ndarray, shape (rows, cols, 3)
        Taxel centres in the frame the centroid is wanted in, metres.
    threshold : float
        Smallest normal reading of an active taxel, newtons.

    Returns
    -------
    PatchForce or None
        ``None`` when no taxel is active.
    """
    active = readings[..., 2] >= max(threshold, np.finfo(float).tiny)
    sensed = np.where(active[..., None], readings, 0.0)
    normal = sensed[..., 2]
    force = float(normal.sum())
    if force <= 0.0:
        return None
    centroid = (normal[..., None] * centers).sum(axis=(0, 1)) / force
    resultant = sensed.reshape(-1, 3).sum(axis=0)
    return PatchForce(centroid=centroid, force=force, resultant=resultant)


__all__ = ["PatchForce", "patch_force"]
