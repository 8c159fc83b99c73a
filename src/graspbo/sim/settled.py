"""What is checked and measured of an object once it has settled on the table, in any engine.

Pure geometry over the settled object's collision vertices (world frame) and its bounds: is it
a solid, is it resting on the table, where is its lowest point, how far does it reach from its
centre of mass. The PyBullet scene (:class:`graspbo.sim.scene.Scene`) calls these after the
object settles; another engine's scene can call the same.
"""

from __future__ import annotations

import numpy as np

from graspbo.sim.objects import ObjectPlacementError
from graspbo.sim.objects.meshes import is_flat
from graspbo.sim.objects.units import units_hint

#: How far (m) the settled object's lowest surface point may be from the table top; more than a
#: centimetre (a resting contact penetrates by millimetres) means it is not resting there.
RESTING_TOLERANCE = 0.01


def resting_bottom(box_bottom: float, vertices: np.ndarray | None, table_top: float) -> float:
    """The settled object's lowest point: its box's, unless that is more than
    :data:`RESTING_TOLERANCE` from the table top, then its lowest collision vertex (of
    ``vertices (n, 3)``, world frame).

    An engine's box of a convex hull can be the hull's own box turned with the body, so an
    object that rolled while settling (a blob) has a box reaching centimetres below the table
    it rests on; the vertices are where the geometry really is.
    """
    if abs(box_bottom - table_top) <= RESTING_TOLERANCE:
        return box_bottom
    return box_bottom if vertices is None else float(vertices[:, 2].min())


def check_solid(label: str, vertices: np.ndarray | None) -> None:
    """Raise :class:`ObjectPlacementError` when the object's collision mesh (its ``vertices``)
    is flat: a URDF's sheet becomes a hull without an inside, which the hand can touch but never
    close on (a bare mesh is refused before it is loaded, see
    :func:`~graspbo.sim.objects.meshes.solid_problem`)."""
    if vertices is not None and is_flat(vertices):
        extent = float(np.ptp(vertices, axis=0).max())
        raise ObjectPlacementError(
            f"the object {label!r} ({extent:.2f} m across) is flat: its collision shape's "
            "vertices lie in one plane, with no inside to grasp")


def check_resting(label: str, lower: np.ndarray, upper: np.ndarray, table_top: float,
                  finger_length: float, scale: float) -> None:
    """Raise :class:`ObjectPlacementError` when the settled object's lowest point (of its
    bounds ``lower``, ``upper``) is not on the table top (within :data:`RESTING_TOLERANCE`): it
    fell off or sank through; the message names the likely ``--scale``
    (:func:`~graspbo.sim.objects.units.units_hint`, for a hand of ``finger_length`` and an
    object loaded with ``scale``)."""
    if abs(lower[2] - table_top) <= RESTING_TOLERANCE:
        return
    extent = float(np.max(upper - lower))
    hint = units_hint(extent, finger_length, scale)
    advice = ("check its units (--scale) and where it is put (--object-pose)" if hint is None
              else f"{hint}; else check where it is put (--object-pose)")
    raise ObjectPlacementError(
        f"the object {label!r} ({extent:.2f} m across) did not come to rest on the table (its "
        f"lowest point ended {lower[2] - table_top:+.2f} m from the table top): {advice}")


def max_radius(center: np.ndarray, vertices: np.ndarray | None,
               bounds: tuple[np.ndarray, np.ndarray]) -> float:
    """Largest distance from the centre of mass ``center`` to the object's collision geometry
    (its ``vertices``, or the corners of its ``bounds`` when it has none)."""
    if vertices is None:
        lower, upper = bounds
        corners = np.array([[x, y, z] for x in (lower[0], upper[0])
                            for y in (lower[1], upper[1]) for z in (lower[2], upper[2])])
        return float(np.linalg.norm(corners - center, axis=1).max())
    return float(np.linalg.norm(vertices - center, axis=1).max())


__all__ = ["RESTING_TOLERANCE", "check_resting", "check_solid", "max_radius", "resting_bottom"]
