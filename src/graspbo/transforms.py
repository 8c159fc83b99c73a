"""Rotations and rigid transforms in pure NumPy, vectorised over leading axes.

Conventions
-----------
- Quaternions are ``(x, y, z, w)``, PyBullet's order; unit quaternions unless said otherwise.
- Rotation matrices are ``(..., 3, 3)`` and act on column vectors.
- Homogeneous transforms are ``(..., 4, 4)``: rotation block ``[:3, :3]``, translation ``[:3, 3]``.
- Angles are radians; roll-pitch-yaw is URDF's (fixed axes x, then y, then z).

Every function here is a plain function of arrays (no state), so the same math serves the
simulator, the arm's kinematics and the pose space of the optimizer.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray

# ---------------------------------------------------------------------------- quaternions


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Hamilton product ``a b``: the rotation ``b`` followed by ``a``.

    Parameters
    ----------
    a, b : array_like, shape (..., 4)
        Quaternions ``(x, y, z, w)``; the leading axes broadcast.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    qa: FloatArray = np.asarray(a, dtype=float)
    qb: FloatArray = np.asarray(b, dtype=float)
    ax, ay, az, aw = np.moveaxis(qa, -1, 0)
    bx, by, bz, bw = np.moveaxis(qb, -1, 0)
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
    """The inverse rotation of unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    conjugate: FloatArray = np.array(q, dtype=float)
    conjugate[..., :3] *= -1.0
    return conjugate


def quaternion_rotate(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Vectors rotated by unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    v : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    quaternion: FloatArray = np.asarray(q, dtype=float)
    vector: FloatArray = np.asarray(v, dtype=float)
    u, w = quaternion[..., :3], quaternion[..., 3:]
    t = 2.0 * np.cross(u, vector)
    return vector + w * t + np.cross(u, t)


def axis_angle_quaternion(axis: ArrayLike, angle: ArrayLike) -> FloatArray:
    """Quaternions of rotations by ``angle`` about a unit ``axis``.

    Parameters
    ----------
    axis : array_like, shape (3,) or (..., 3)
    angle : array_like, shape (...)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    unit_axis: FloatArray = np.asarray(axis, dtype=float)
    half: FloatArray = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([unit_axis * np.sin(half), np.cos(half)], axis=-1)


def canonical_quaternion(q: ArrayLike) -> FloatArray:
    """``q`` and ``-q`` are the same rotation: the normalized one with ``w >= 0``.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    raw: FloatArray = np.asarray(q, dtype=float)
    unit: FloatArray = raw / np.linalg.norm(raw, axis=-1, keepdims=True)
    return np.where(unit[..., 3:] < 0.0, -unit, unit)


def quaternion_to_matrix(quaternion: ArrayLike) -> FloatArray:
    """Rotation matrices of quaternions (normalized first).

    Parameters
    ----------
    quaternion : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    raw: FloatArray = np.asarray(quaternion, dtype=float)
    if raw.shape == (4,):
        return _quaternion_to_matrix_one(raw)
    q: FloatArray = raw / np.linalg.norm(raw, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def matrix_to_quaternion(rotation: ArrayLike) -> FloatArray:
    """Unit quaternions of rotation matrices, with ``w >= 0``.

    Parameters
    ----------
    rotation : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    m: FloatArray = np.asarray(rotation, dtype=float)
    if m.shape == (3, 3):
        return _matrix_to_quaternion_one(m)
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    # Four candidate formulas; each row uses the one with the largest (best-conditioned) pivot.
    candidates = np.stack(
        [
            np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
                      m[..., 1, 0] - m[..., 0, 1], 1 + trace], -1),
            np.stack([1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2], m[..., 0, 1] + m[..., 1, 0],
                      m[..., 0, 2] + m[..., 2, 0], m[..., 2, 1] - m[..., 1, 2]], -1),
            np.stack([m[..., 0, 1] + m[..., 1, 0], 1 + m[..., 1, 1] - m[..., 0, 0] - m[..., 2, 2],
                      m[..., 1, 2] + m[..., 2, 1], m[..., 0, 2] - m[..., 2, 0]], -1),
            np.stack([m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1],
                      1 + m[..., 2, 2] - m[..., 0, 0] - m[..., 1, 1], m[..., 1, 0] - m[..., 0, 1]],
                     -1),
        ],
        -2,
    )
    pivots = np.stack([trace, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]], -1)
    best = np.argmax(pivots, axis=-1)
    chosen = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    chosen = chosen / np.linalg.norm(chosen, axis=-1, keepdims=True)
    return np.where(chosen[..., 3:4] < 0, -chosen, chosen)


def _norm4(a: float, b: float, c: float, d: float) -> float:
    """The Euclidean norm of four floats, summed in the order of NumPy's reduction over them."""
    return math.sqrt(a * a + b * b + c * c + d * d)


def _quaternion_to_matrix_one(raw: FloatArray) -> FloatArray:
    """:func:`quaternion_to_matrix` of one quaternion ``(4,)``, in Python floats (the closing and
    lifting loops convert one pose per simulation step, where the array path's overhead is
    most of the cost); bit-equal to the array path."""
    x0, y0, z0, w0 = (float(v) for v in raw)
    norm = _norm4(x0, y0, z0, w0)
    x, y, z, w = x0 / norm, y0 / norm, z0 / norm, w0 / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _matrix_to_quaternion_one(m: FloatArray) -> FloatArray:
    """:func:`matrix_to_quaternion` of one matrix ``(3, 3)``, in Python floats; bit-equal to
    the array path (the same pivot, formulas and normalization)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = m.tolist()
    trace = m00 + m11 + m22
    pivots = (trace, m00, m11, m22)
    best = pivots.index(max(pivots))
    if best == 0:
        q = (m21 - m12, m02 - m20, m10 - m01, 1 + trace)
    elif best == 1:
        q = (1 + m00 - m11 - m22, m01 + m10, m02 + m20, m21 - m12)
    elif best == 2:
        q = (m01 + m10, 1 + m11 - m00 - m22, m12 + m21, m02 - m20)
    else:
        q = (m02 + m20, m12 + m21, 1 + m22 - m00 - m11, m10 - m01)
    norm = _norm4(*q)
    sign = -1.0 if q[3] / norm < 0 else 1.0
    return np.array([sign * (v / norm) for v in q])


# ---------------------------------------------------------------------------- rotation matrices


def rpy_matrix(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rotation matrix of URDF roll-pitch-yaw angles (fixed axes x, y, z): ``Rz Ry Rx``.

    Parameters
    ----------
    roll, pitch, yaw : float

    Returns
    -------
    ndarray, shape (3, 3)
    """
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def yaw_matrix(angle: float) -> FloatArray:
    """Rotation about z by ``angle``.

    Parameters
    ----------
    angle : float

    Returns
    -------
    ndarray, shape (3, 3)
    """
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def axis_angle(axis: ArrayLike, angles: ArrayLike) -> FloatArray:
    """Rotations about one unit ``axis`` by each of ``angles`` (Rodrigues' formula).

    Parameters
    ----------
    axis : array_like, shape (3,)
    angles : array_like, shape (n,)

    Returns
    -------
    ndarray, shape (n, 3, 3)
    """
    x, y, z = np.asarray(axis, dtype=float)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    theta: FloatArray = np.asarray(angles, dtype=float)
    s = np.sin(theta)[:, None, None]
    c = np.cos(theta)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def rotation_angle(r_a: ArrayLike, r_b: ArrayLike) -> FloatArray:
    """Angle of the relative rotation ``r_a^T r_b``, in ``[0, pi]``.

    Parameters
    ----------
    r_a, r_b : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)
    """
    a: FloatArray = np.asarray(r_a, dtype=float)
    b: FloatArray = np.asarray(r_b, dtype=float)
    relative = np.einsum("...ji,...jk->...ik", a, b)
    cosine = (np.trace(relative, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.arccos(np.clip(cosine, -1.0, 1.0))


def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """Angles moved into ``[-pi, pi)`` by whole turns.

    Parameters
    ----------
    angle : array_like, shape (...)

    Returns
    -------
    ndarray, shape (...)
        A NumPy scalar for a scalar input.
    """
    return np.remainder(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi


# ---------------------------------------------------------------------------- transforms


def transform(rotation: ArrayLike, translation: ArrayLike) -> FloatArray:
    """Homogeneous transform of a rotation and a translation.

    Parameters
    ----------
    rotation : array_like, shape (3, 3)
    translation : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (4, 4)
    """
    matrix: FloatArray = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def pose_transform(position: ArrayLike, quaternion: ArrayLike) -> FloatArray:
    """Homogeneous transform of a position and a quaternion (PyBullet's pose pair).

    Parameters
    ----------
    position : array_like, shape (3,)
    quaternion : array_like, shape (4,)

    Returns
    -------
    ndarray, shape (4, 4)
    """
    return transform(quaternion_to_matrix(quaternion), position)


def invert_transform(matrix: ArrayLike) -> FloatArray:
    """Inverse of rigid transforms, in closed form: ``[R^T, -R^T t]``.

    Parameters
    ----------
    matrix : array_like, shape (..., 4, 4)

    Returns
    -------
    ndarray, shape (..., 4, 4)
    """
    rigid: FloatArray = np.asarray(matrix, dtype=float)
    rotation_t = np.swapaxes(rigid[..., :3, :3], -1, -2)
    inverse = np.zeros_like(rigid)
    inverse[..., :3, :3] = rotation_t
    inverse[..., :3, 3] = -np.einsum("...ij,...j->...i", rotation_t, rigid[..., :3, 3])
    inverse[..., 3, 3] = 1.0
    return inverse


def apply_transform(matrix: ArrayLike, points: ArrayLike) -> FloatArray:
    """Points mapped by a rigid transform: ``R p + t``.

    Parameters
    ----------
    matrix : array_like, shape (4, 4)
    points : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    rigid: FloatArray = np.asarray(matrix, dtype=float)
    mapped: FloatArray = np.asarray(points, dtype=float)
    return mapped @ rigid[:3, :3].T + rigid[:3, 3]
