"""The L1 grasp wrench space: convex hull of the union of the primitive wrenches (qhull)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from graspbo.arrays import FloatArray
from graspbo.grasp.tolerances import FLATNESS_TOLERANCE, RANK_TOLERANCE

#: Wrench-space dimension: three force and three (scaled) torque coordinates.
WRENCH_DIM = 6
#: The wrench that holds an object against gravity in a z-up world: an upward force through
#: the centre of mass (no torque about it).
UP_WRENCH = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])

#: Qhull options. Joggled input ("QJ") yields simplicial facets and, in 6-D, runs about twice as
#: fast as exact merging ("Qx", GraspIt!'s choice); it is deterministic and moves epsilon and
#: volume by about 1e-10 relative. Flat inputs, which joggling would inflate into slivers, are
#: rejected before qhull runs.
QHULL_OPTIONS = "QJ"


@dataclass(frozen=True)
class WrenchSpace:
    """Raw (unnormalized) properties of a grasp wrench space.

    Attributes
    ----------
    epsilon : float
        Distance from the origin to the nearest hull facet when the grasp is in force closure,
        else 0. Scaled wrench units (the force unit when normal forces are 1).
    volume : float
        6-D volume of the hull; 0 when the hull is not full-dimensional.
    force_closure : bool
        The origin lies inside every facet by more than the margin.
    reason : str or None
        Why there is no force closure.
    support : float
        How far the hull reaches from the origin along :data:`UP_WRENCH` when the grasp is in
        force closure, else 0: the largest upward force through the centre of mass the
        contacts can apply with unit total normal force, i.e. the object's weight they hold per
        unit of grip force. Scaled wrench units, like ``epsilon``, which is the same distance
        minimized over every direction.
    """

    epsilon: float
    volume: float
    force_closure: bool
    reason: str | None
    support: float = 0.0


def wrench_space(points: FloatArray, *, margin: float) -> WrenchSpace:
    """Analyze the convex hull of primitive wrenches.

    Degenerate sets (fewer than 7 wrenches, rank below 6, flat sets, qhull failures) give a
    :class:`WrenchSpace` without force closure and with a reason; this never raises.

    Parameters
    ----------
    points : ndarray, shape (n, 6)
        Primitive wrenches.
    margin : float
        Required distance of the origin inside every facet for force closure.
    """
    count = len(points)
    if count <= WRENCH_DIM:
        return WrenchSpace(
            0.0, 0.0, False, f"{count} primitive wrenches; a 6-D wrench space needs at least 7"
        )
    if not np.all(np.isfinite(points)):
        return WrenchSpace(0.0, 0.0, False, "primitive wrenches are not finite (overflow)")
    singular = np.linalg.svd(points, compute_uv=False)
    rank = int(np.sum(singular > RANK_TOLERANCE * singular[0])) if singular[0] > 0 else 0
    if rank < WRENCH_DIM:
        return WrenchSpace(
            0.0, 0.0, False, f"the primitive wrenches span only {rank} of the 6 wrench dimensions"
        )
    centered = points - points.mean(axis=0)
    spread = np.linalg.svd(centered, compute_uv=False)
    if spread[-1] <= FLATNESS_TOLERANCE * spread[0]:
        return WrenchSpace(
            0.0, 0.0, False, "the primitive wrenches lie in a 5-D hyperplane (flat wrench space)"
        )
    try:
        hull = ConvexHull(points, qhull_options=QHULL_OPTIONS)
    except (QhullError, ValueError) as error:
        summary = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        return WrenchSpace(0.0, 0.0, False, f"degenerate wrench set, qhull failed: {summary}")
    volume = float(hull.volume)
    volume = volume if np.isfinite(volume) and volume > 0.0 else 0.0
    # equations rows are [n_f, b_f] with unit outward n_f; inside means n_f . w + b_f <= 0.
    depth = float(-np.max(hull.equations[:, -1]))
    if not np.isfinite(depth) or depth <= margin:
        return WrenchSpace(
            0.0,
            volume,
            False,
            f"origin not strictly inside the grasp wrench space (depth {depth:.3g} <= margin "
            f"{margin:.3g})",
        )
    return WrenchSpace(depth, volume, True, None, reach(hull.equations, UP_WRENCH))


def reach(equations: FloatArray, direction: FloatArray) -> float:
    """The largest ``t`` with ``t * direction`` inside the hull of facets ``equations`` (rows
    ``[n_f, b_f]``, inside ``n_f . w + b_f <= 0``, in any dimension) that holds the origin: the
    nearest facet the ray crosses, ``min(-b_f / (n_f . direction))`` over the facets it leaves
    through."""
    along = equations[:, :-1] @ np.asarray(direction, dtype=float)
    leaving = along > 0.0
    if not np.any(leaving):
        return 0.0
    return float(np.min(-equations[leaving, -1] / along[leaving]))
