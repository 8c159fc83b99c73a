"""Contact frames, linearized friction cones, primitive wrenches and the grasp matrix.

Hard-finger (point contact with Coulomb friction) model. Torques are divided by a characteristic
length ``torque_scale`` of the object (GraspIt! uses the object's maximum radius, the largest
distance from the centre of mass to its surface), so that force and torque coordinates share the
unit of force and neither dominates the wrench-space metrics.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.grasp.contact import Contact
from graspbo.grasp.tolerances import FRAME_GAP_TOLERANCE


def contact_arrays(contacts: Sequence[Contact]) -> tuple[FloatArray, FloatArray]:
    """Stack contact positions and inward unit normals.

    Returns
    -------
    positions, normals : ndarray, shape (k, 3)
    """
    for contact in contacts:
        if not isinstance(contact, Contact):
            raise TypeError(f"expected Contact objects, got {type(contact).__name__}")
    if not contacts:
        empty = np.zeros((0, 3))
        return empty, empty.copy()
    positions = np.array([c.position for c in contacts], dtype=float)
    normals = np.array([c.normal for c in contacts], dtype=float)
    return positions, normals


def patch_radii(contacts: Sequence[Contact]) -> FloatArray | None:
    """Every contact's :attr:`~graspbo.grasp.contact.Contact.patch_radius`, shape (k,), or
    ``None`` when all are point contacts (the hard-finger model, computed as before)."""
    radii = np.array([c.patch_radius for c in contacts], dtype=float)
    return radii if np.any(radii > 0.0) else None


def skew(vectors: FloatArray) -> FloatArray:
    """Cross-product matrices ``S(v)`` with ``S(v) @ x == cross(v, x)``, shape (..., 3, 3)."""
    x, y, z = vectors[..., 0], vectors[..., 1], vectors[..., 2]
    zero = np.zeros_like(x)
    return np.stack(
        [
            np.stack([zero, -z, y], axis=-1),
            np.stack([z, zero, -x], axis=-1),
            np.stack([-y, x, zero], axis=-1),
        ],
        axis=-2,
    )


def _any_tangent(normals: FloatArray) -> FloatArray:
    """A unit vector orthogonal to each normal, from the world axis least aligned with it."""
    axes = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    tangent = np.cross(axes, normals)
    unit: FloatArray = tangent / np.linalg.norm(tangent, axis=1, keepdims=True)
    return unit


def contact_frames(positions: FloatArray, normals: FloatArray, center: FloatArray) -> FloatArray:
    """Orthonormal contact frames ``R_i = [t1 t2 n]`` (columns), shape (k, 3, 3).

    The tangent ``t1`` orients the linearized friction cone, which is why it is taken from the
    grasp itself rather than from world axes: it is the principal direction, within the tangent
    plane, of the moment ``M = sum_j n_j n_j^T + sum_j r_j r_j^T / max_j |r_j|^2`` with
    ``r_j = p_j - c``. ``M`` moves with the grasp under a rigid motion and does not depend on the
    order of the contacts, so the cone edges (an even number of them, where the sign of ``t1``
    does not matter) and every metric built on them are invariant to both. When the projected
    moment is isotropic (a rotational symmetry of the grasp about ``n_i``, e.g. a lone contact),
    no grasp direction exists and ``t1`` falls back to a world-axis construction.

    Parameters
    ----------
    positions, normals : ndarray, shape (k, 3)
        Contact points (metres) and inward unit normals, world frame.
    center : ndarray, shape (3,)
        Object centre of mass, world frame.
    """
    if len(normals) == 0:
        return np.zeros((0, 3, 3))
    radii = positions - center
    largest = float(np.max(np.linalg.norm(radii, axis=1)))
    moment = normals.T @ normals
    if largest > 0.0:
        scaled = radii / largest
        moment = moment + scaled.T @ scaled
    u = _any_tangent(normals)
    v = np.cross(normals, u)
    a = np.einsum("ki,ij,kj->k", u, moment, u)
    b = np.einsum("ki,ij,kj->k", u, moment, v)
    c = np.einsum("ki,ij,kj->k", v, moment, v)
    angle = 0.5 * np.arctan2(2.0 * b, a - c)
    gap = np.hypot(a - c, 2.0 * b)
    angle = np.where(gap > FRAME_GAP_TOLERANCE * np.trace(moment), angle, 0.0)
    t1 = np.cos(angle)[:, None] * u + np.sin(angle)[:, None] * v
    t2 = np.cross(normals, t1)
    return np.stack([t1, t2, normals], axis=-1)


def cone_edges(frames: FloatArray, mu: float, edges: int) -> FloatArray:
    """Edges of the linearized friction cones for a unit normal force, shape (k, m, 3).

    Edge ``j`` of contact ``i`` is ``n_i + mu (cos(2 pi j / m) t1_i + sin(2 pi j / m) t2_i)``.
    A frictionless contact (``mu == 0``) has the single edge ``n_i`` (``m`` is then 1).
    """
    if mu == 0.0:
        return frames[:, None, :, 2].copy()
    theta = 2.0 * np.pi * np.arange(edges) / edges
    tangential = np.cos(theta)[:, None, None] * frames[None, :, :, 0]
    tangential = tangential + np.sin(theta)[:, None, None] * frames[None, :, :, 1]
    directions = frames[None, :, :, 2] + mu * tangential
    return np.swapaxes(directions, 0, 1)


def primitive_wrenches(
    positions: FloatArray,
    normals: FloatArray,
    *,
    mu: float,
    edges: int,
    center: FloatArray,
    torque_scale: float,
    patches: FloatArray | None = None,
) -> FloatArray:
    """Primitive contact wrenches ``[s; (p - c) x s / torque_scale]``, shape (k * m, 6).

    One wrench per friction-cone edge ``s`` of each contact, for a unit normal force; rows are
    grouped by contact (the ``m`` edges of contact 0 first). With ``patches`` (shape (k,),
    metres: :attr:`graspbo.grasp.contact.Contact.patch_radius`) the contacts are soft fingers
    (linearized): each edge comes twice, its torque plus and minus
    ``mu * patch * n / torque_scale`` (the moment about the normal a unit normal force can
    transmit), so rows are ``2 m`` per contact, the plus copies first. ``None`` (or all zero)
    is the hard-finger model.
    """
    frames = contact_frames(positions, normals, center)
    directions = cone_edges(frames, mu, edges)
    radii = (positions - center)[:, None, :]
    torques = np.cross(radii, directions) / torque_scale
    if patches is None or not np.any(patches > 0.0):
        return np.concatenate([directions, torques], axis=-1).reshape(-1, 6)
    twist = (mu * patches[:, None] * frames[:, :, 2] / torque_scale)[:, None, :]
    twist = np.broadcast_to(twist, torques.shape)
    soft = [np.concatenate([directions, torques + sign * twist], axis=-1) for sign in (1.0, -1.0)]
    return np.concatenate(soft, axis=1).reshape(-1, 6)


def grasp_matrix(
    positions: FloatArray, normals: FloatArray, *, center: FloatArray, torque_scale: float
) -> FloatArray:
    """Hard-finger grasp matrix ``G = [G_1 ... G_k]``, shape (6, 3k).

    ``G_i = [R_i; S(p_i - c) R_i / torque_scale]`` maps the contact force of contact ``i``,
    written in its contact frame ``R_i = [t1 t2 n]``, to the object wrench about ``c``.
    """
    frames = contact_frames(positions, normals, center)
    torque_rows = skew(positions - center) @ frames / torque_scale
    blocks = np.concatenate([frames, torque_rows], axis=1)
    return np.concatenate(list(blocks), axis=1) if len(blocks) else np.zeros((6, 0))
