"""Matérn 5/2 ARD kernel as functions of scaled squared distances.

With ``r² = Σ_k (x_k - x'_k)² / ℓ_k²`` and ``s = √5 r``::

    k(r) = σ² (1 + s + s²/3) exp(-s)
    g(r) = σ² (5/3) (1 + s) exp(-s)        so that
    ∂k/∂x_k = -g Δ_k / ℓ_k²   and   ∂k/∂log ℓ_k = g Δ_k² / ℓ_k²   (Δ = x - x').

``g`` has no singularity at ``r = 0``, which keeps every gradient finite at data points.

Periodic coordinates. A coordinate whose unit interval is a circle (0 and 1 the same point, an
angle's full turn) enters ``r²`` through its chord instead of its difference: ``δ = sin(πΔ)/π``,
the distance of the points ``e(u) = (cos 2πu, sin 2πu) / 2π`` (:func:`embed_periodic`), so the
kernel stays positive definite, equals the plain one for small ``Δ`` and is periodic in each
such coordinate. Then ``∂δ²/∂x = 2 δ cos(πΔ)`` takes the place of ``2Δ``.
"""

from __future__ import annotations

import numpy as np

from graspbo.arrays import BoolArray, FloatArray

SQRT5 = float(np.sqrt(5.0))


def matern52(r2: FloatArray, signal_variance: float | FloatArray) -> FloatArray:
    """Kernel value from the scaled squared distance ``r2`` (any shape, broadcasting σ²)."""
    s = np.sqrt(np.maximum(r2, 0.0))
    s *= SQRT5
    k = s * s
    k *= 1.0 / 3.0
    k += s
    k += 1.0
    np.negative(s, out=s)
    np.exp(s, out=s)
    k *= s
    k *= signal_variance
    return k


def matern52_and_slope(
    r2: FloatArray, signal_variance: float | FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Kernel value ``k`` and the slope factor ``g`` (see module docstring) from ``r2``."""
    s = SQRT5 * np.sqrt(np.maximum(r2, 0.0))
    e = signal_variance * np.exp(-s)
    return e * (1.0 + s + s * s / 3.0), e * (5.0 / 3.0) * (1.0 + s)


def chords(diff: FloatArray, periodic: BoolArray | None) -> FloatArray:
    """The differences ``diff (..., d)`` as the kernel sees them: unchanged, and the chord
    ``sin(πΔ)/π`` in the coordinates where ``periodic (d,)`` is true."""
    if periodic is None or not periodic.any():
        return diff
    seen = diff.copy()
    seen[..., periodic] = np.sin(np.pi * diff[..., periodic]) / np.pi
    return seen


def squares_and_half_slopes(diff: FloatArray, periodic: BoolArray | None
                            ) -> tuple[FloatArray, FloatArray]:
    """Per coordinate of ``diff (..., d)``, the squared distance the kernel sees and half its
    derivative w.r.t. the first point: ``Δ²`` and ``Δ``, and in the periodic coordinates
    ``δ²`` and ``δ cos(πΔ) = sin(2πΔ) / 2π``."""
    squares = diff * diff
    if periodic is None or not periodic.any():
        return squares, diff
    angle = np.pi * diff[..., periodic]
    sine, cosine = np.sin(angle), np.cos(angle)
    squares[..., periodic] = (sine / np.pi) ** 2
    slopes = diff.copy()
    slopes[..., periodic] = sine * cosine / np.pi
    return squares, slopes


def embed_periodic(u: FloatArray, periodic: BoolArray | None) -> FloatArray:
    """Points ``u (q, d)`` with every periodic coordinate replaced by its two circle coordinates
    ``(cos 2πu, sin 2πu) / 2π``, appended after the other coordinates: ``(q, d + p)``. Squared
    distances of the embedded points are those of :func:`chords`, per coordinate."""
    if periodic is None or not periodic.any():
        return u
    angle = 2.0 * np.pi * u[:, periodic]
    embedded: FloatArray = np.hstack([u[:, ~periodic], np.cos(angle) / (2.0 * np.pi),
                                      np.sin(angle) / (2.0 * np.pi)])
    return embedded


def embed_scales(per_coordinate: FloatArray, periodic: BoolArray | None) -> FloatArray:
    """Per-coordinate factors ``(..., d)`` (e.g. ``1/ℓ²``) laid out like
    :func:`embed_periodic`'s coordinates: ``(..., d + p)``."""
    if periodic is None or not periodic.any():
        return per_coordinate
    circle = per_coordinate[..., periodic]
    scales: FloatArray = np.concatenate([per_coordinate[..., ~periodic], circle, circle],
                                        axis=-1)
    return scales


def per_dimension_sq_distances(a: FloatArray, b: FloatArray,
                               periodic: BoolArray | None = None) -> FloatArray:
    """Unscaled squared distances per dimension, shape ``(d, len(a), len(b))`` (chords in the
    ``periodic (d,)`` coordinates)."""
    diff = chords(a[:, None, :] - b[None, :, :], periodic).transpose(2, 0, 1)
    return diff * diff


def scaled_sq_distances(a: FloatArray, b: FloatArray, lengthscales: FloatArray,
                        periodic: BoolArray | None = None) -> FloatArray:
    """``r²`` between rows of ``a (na, d)`` and ``b (nb, d)``, exact differences (chords in
    the ``periodic (d,)`` coordinates), ``(na, nb)``."""
    diff = chords(a[:, None, :] - b[None, :, :], periodic) / lengthscales
    r2: FloatArray = np.einsum("ijk,ijk->ij", diff, diff)
    return r2
