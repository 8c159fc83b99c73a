"""The unscented transform of a Gaussian input noise on the unit cube (Nogueira et al. 2016).

A point ``u`` executed as ``u + e`` with ``e ~ N(0, Σ)``, ``Σ = diag(σ²)``, is represented by
``2d + 1`` sigma points: ``u`` itself and ``u ± (√((d + κ) Σ))_i`` (the ``i``-th column of the
matrix square root), with weights ``κ / (d + κ)`` for ``u`` and ``1 / (2 (d + κ))`` for each of
the others. Their weighted mean is ``u`` and their weighted covariance is ``Σ``; a weighted sum
of a function's values at them approximates its expectation under the noise.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import BoolArray, FloatArray
from graspbo.bo.gp import GaussianProcess


class UnscentedTransform:
    """Sigma points and weights for a diagonal input-noise covariance on the unit cube.

    Parameters
    ----------
    std
        Standard deviation of the input noise per dimension, in unit-cube coordinates,
        shape ``(d,)``; zero for a dimension without noise.
    kappa
        Spread parameter ``κ > 0`` (default 1.0, as BayesOpt's ``criteria_uei``).
    periodic
        Which coordinates ``(d,)`` are circles (default none): sigma points are not clipped in
        them, the GP being periodic there.

    Attributes
    ----------
    offsets
        Sigma points minus their centre, shape ``(2d + 1, d)``: the zero row first, then
        ``+`` and ``-`` the columns of ``√((d + κ) Σ)``.
    weights
        Their weights, shape ``(2d + 1,)``, positive, summing to one.
    """

    def __init__(self, std: ArrayLike, kappa: float = 1.0,
                 periodic: BoolArray | None = None) -> None:
        sd = np.asarray(std, dtype=float)
        if sd.ndim != 1 or sd.size == 0 or not np.all(np.isfinite(sd)) or np.any(sd < 0):
            raise ValueError(f"input-noise standard deviations must be a non-empty 1-D array of "
                             f"finite values >= 0, got {std!r}")
        if not (np.isfinite(kappa) and kappa > 0):
            raise ValueError(f"kappa must be positive (the weights must be), got {kappa}")
        dim = sd.size
        root = np.diag(np.sqrt(dim + kappa) * sd)  # √((d + κ) Σ) for a diagonal Σ
        self.offsets: FloatArray = np.vstack([np.zeros(dim), root.T, -root.T])
        self.weights: FloatArray = np.concatenate(
            [[kappa / (dim + kappa)], np.full(2 * dim, 0.5 / (dim + kappa))]
        )
        self.log_weights: FloatArray = np.log(self.weights)
        self.periodic: BoolArray = (np.zeros(dim, dtype=bool) if periodic is None
                                    else np.asarray(periodic, dtype=bool))

    @property
    def n_points(self) -> int:
        """Number of sigma points ``2d + 1``."""
        return int(self.weights.size)

    def sigma_points(self, u: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Sigma points of each row of ``u (q, d)``, clipped to the unit cube but in the
        periodic coordinates.

        Returns
        -------
        points
            Shape ``(2d + 1, q, d)``; coordinates that leave ``[0, 1]`` are clipped to it (the
            noise model then no longer has the stated covariance there) unless periodic.
        free
            Shape ``(2d + 1, q, d)``: where no clipping happened, i.e. where the point's
            coordinate moves with ``u`` (its derivative is 1 there and 0 elsewhere).
        """
        raw = np.asarray(u, dtype=float)[None, :, :] + self.offsets[:, None, :]
        free: BoolArray = ((raw >= 0.0) & (raw <= 1.0)) | self.periodic
        points: FloatArray = np.where(self.periodic, raw, np.clip(raw, 0.0, 1.0))
        return points, free

    def expected_mean(self, gp: GaussianProcess, u: FloatArray) -> FloatArray:
        """``Σ_i w_i μ(u^i)`` at each row of ``u (q, d)``, with ``μ`` averaged over the GP's
        hyperparameter samples; shape ``(q,)``. All sigma points go to one prediction."""
        points, _ = self.sigma_points(u)
        s, q, dim = points.shape
        mean = gp.predict(points.reshape(s * q, dim)).mean.mean(axis=0).reshape(s, q)
        expected: FloatArray = self.weights @ mean
        return expected
