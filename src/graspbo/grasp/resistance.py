"""Transport resistance: the largest force through the centre of mass a grasp resists in the
worst of the directions carrying the object loads it in.

An arm that carries an object accelerates it, stops it and turns the wrist: the hand must then
resist inertial loads of the order of the object's weight in any direction, not only its
weight, downwards. A load ``F`` on the object through its centre of mass (its weight, or
``-m a`` under an acceleration ``a``) is resisted when the contacts can apply ``-F``; with unit
total normal force (the L1 grasp wrench space, the convex hull of the union of the primitive
wrenches) the largest ``t`` with ``t d`` in the hull is the load along ``-d`` the grasp holds per
unit of grip force. The metric is the smallest such ``t`` over the six world axis directions
``+-x, +-y, +-z`` (forces, no torque; :data:`TRANSPORT_LOADS`): a horizontal move loads the
object along ``+-x`` and ``+-y``, a stop reverses the load, and gravity with a vertical
acceleration or a tilted wrist loads it along ``+-z``.

It generalizes the gravity support ``sup`` (the same reach along ``+z`` alone, Borst, Fischer &
Hirzinger 2004's task-wrench form of Ferrari and Canny's measure) to the set of transport
loads, and lies between Ferrari and Canny's epsilon (the reach minimized over every wrench
direction, torques included) and ``sup``.

The hull is taken in the linear span of the primitive wrenches, so the reach is defined for
grasps that cannot resist every torque too (a two-finger pinch spins about the line through its
contacts but resists forces through the centre in every direction); a direction leaving the
span is not resisted at all (reach 0). The world's z axis points up.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from graspbo.arrays import FloatArray
from graspbo.grasp.gws import QHULL_OPTIONS, WRENCH_DIM, reach
from graspbo.grasp.tolerances import RANK_TOLERANCE

#: The loads of a transport: unit forces along the six world axis directions, no torque, as
#: rows ``[force; torque]`` of wrench space.
TRANSPORT_LOADS = np.concatenate([np.vstack([np.eye(3), -np.eye(3)]), np.zeros((6, 3))],
                                 axis=1)


def load_reaches(points: FloatArray, loads: FloatArray = TRANSPORT_LOADS) -> FloatArray:
    """How far the hull of ``points`` reaches from the origin along each load direction.

    Parameters
    ----------
    points : ndarray, shape (n, 6)
        Primitive wrenches (unit normal force each).
    loads : ndarray, shape (k, 6)
        Directions of wrench space (default :data:`TRANSPORT_LOADS`).

    Returns
    -------
    ndarray, shape (k,)
        The largest ``t >= 0`` with ``t * load`` in the hull, per load; 0 for every load when
        the origin is not inside the hull (relative to its span), or the set is degenerate
        (qhull fails), and for a load outside the span of the wrenches.
    """
    directions = np.asarray(loads, dtype=float).reshape(-1, WRENCH_DIM)
    zero = np.zeros(len(directions))
    if len(points) == 0 or not np.all(np.isfinite(points)):
        return zero
    _, singular, basis = np.linalg.svd(points, full_matrices=False)
    rank = int(np.sum(singular > RANK_TOLERANCE * singular[0])) if singular[0] > 0 else 0
    if rank < 2 or len(points) <= rank:
        return zero
    span = basis[:rank]  # rows: an orthonormal basis of the wrenches' span
    try:
        hull = ConvexHull(points @ span.T, qhull_options=QHULL_OPTIONS)
    except (QhullError, ValueError):
        return zero
    if np.max(hull.equations[:, -1]) >= 0.0:  # the origin is not strictly inside
        return zero
    inside = directions @ span.T
    outside = np.linalg.norm(directions - inside @ span, axis=1)
    reaches = np.array([reach(hull.equations, direction) for direction in inside])
    resisted = outside <= RANK_TOLERANCE * np.linalg.norm(directions, axis=1)
    return np.where(resisted, reaches, 0.0)


def transport_resistance(points: FloatArray, loads: FloatArray = TRANSPORT_LOADS) -> float:
    """The smallest reach of the hull of ``points`` over ``loads`` (module docstring): the
    force through the centre of mass the grasp resists in its worst transport direction, per
    unit of total normal force. Scaled wrench units, like epsilon; 0 when some load is not
    resisted."""
    return float(np.min(load_reaches(points, loads)))


__all__ = ["TRANSPORT_LOADS", "load_reaches", "transport_resistance"]
