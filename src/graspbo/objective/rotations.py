"""Quaternion arithmetic for palm poses, vectorised, in PyBullet's ``(x, y, z, w)`` order.

Every function takes arrays of shape ``(..., 4)`` (quaternions) or ``(..., 3)`` (vectors) and
broadcasts over the leading axes. Quaternions are unit quaternions unless said otherwise.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Hamilton product ``a b`` (the rotation ``b`` followed by ``a``), shape ``(..., 4)``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quaternion_conjugate(q: ArrayLike) -> FloatArray:
    """The inverse rotation of unit quaternions ``q``, shape ``(..., 4)``."""
    q = np.array(q, dtype=float)
    q[..., :3] *= -1.0
    return q


def rotate(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Vectors ``v`` (``(..., 3)``) rotated by unit quaternions ``q`` (``(..., 4)``)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    u, w = q[..., :3], q[..., 3:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def axis_angle_quaternion(axis: ArrayLike, angle: ArrayLike) -> FloatArray:
    """Rotation by ``angle`` (radians, ``(...)``) about unit ``axis`` (``(3,)`` or ``(..., 3)``)."""
    axis = np.asarray(axis, dtype=float)
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1)


def canonical(q: ArrayLike) -> FloatArray:
    """``q`` and ``-q`` are the same rotation: return the one with ``w >= 0``, normalized."""
    arr = np.asarray(q, dtype=np.float64)
    unit: FloatArray = arr / np.linalg.norm(arr, axis=-1, keepdims=True)
    return np.where(unit[..., 3:] < 0.0, -unit, unit)
