"""Shared grasp builders for the grasp-analysis tests."""

from __future__ import annotations

import numpy as np

from graspbo.grasp import Contact


def ring_contacts(count: int, radius: float = 0.05, height: float = 0.0) -> list[Contact]:
    """``count`` contacts evenly spaced on a horizontal circle, normals pointing at its axis."""
    angles = 2.0 * np.pi * np.arange(count) / count
    return [
        Contact(
            position=[radius * np.cos(a), radius * np.sin(a), height],
            normal=[-np.cos(a), -np.sin(a), 0.0],
        )
        for a in angles
    ]


def rotation_matrix(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q
