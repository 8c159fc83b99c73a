"""Matérn 5/2 ARD kernel as functions of scaled squared distances.

With ``r² = Σ_k (x_k - x'_k)² / ℓ_k²`` and ``s = √5 r``::

    k(r) = σ² (1 + s + s²/3) exp(-s)
    g(r) = σ² (5/3) (1 + s) exp(-s)        so that
    ∂k/∂x_k = -g Δ_k / ℓ_k²   and   ∂k/∂log ℓ_k = g Δ_k² / ℓ_k²   (Δ = x - x').

``g`` has no singularity at ``r = 0``, which keeps every gradient finite at data points.
"""

from __future__ import annotations

import numpy as np

from graspbo.arrays import FloatArray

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


def per_dimension_sq_distances(a: FloatArray, b: FloatArray) -> FloatArray:
    """Unscaled squared differences per dimension, shape ``(d, len(a), len(b))``."""
    diff = a.T[:, :, None] - b.T[:, None, :]
    return diff * diff


def scaled_sq_distances(a: FloatArray, b: FloatArray, lengthscales: FloatArray) -> FloatArray:
    """``r²`` between rows of ``a (na, d)`` and ``b (nb, d)``, exact differences, ``(na, nb)``."""
    diff = (a[:, None, :] - b[None, :, :]) / lengthscales
    r2: FloatArray = np.einsum("ijk,ijk->ij", diff, diff)
    return r2
