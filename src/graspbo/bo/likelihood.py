"""Log marginal likelihood of the GP and its gradient, for the hyperparameter learners.

The constant mean is profiled out: for each ``theta`` it takes its generalized-least-squares
value ``m̂ = 1ᵀK⁻¹y / 1ᵀK⁻¹1``, the maximizer of the likelihood over the mean. By the envelope
theorem the gradient of the profiled likelihood is the partial gradient at fixed ``m̂``.
Per-dimension squared distances are computed once per data set, so one evaluation costs a kernel
combination and a Cholesky factorization; the samplers evaluate many ``theta`` in one batch.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from graspbo.arrays import BoolArray, FloatArray
from graspbo.bo.constants import NOISE_FLOOR
from graspbo.bo.hyperparameters import HyperPrior
from graspbo.bo.kernel import SQRT5, per_dimension_sq_distances

_LOG_2PI = float(np.log(2.0 * np.pi))


class MarginalLikelihood:
    """``log p(y | X, theta)`` for fixed data, with the constant mean profiled out.

    Parameters
    ----------
    x
        Inputs on the unit cube, shape ``(n, d)``.
    y
        Standardized outputs, shape ``(n,)``.
    prior
        Defines the layout of ``theta`` and the fixed noise when it is not learned.
    periodic
        Which coordinates ``(d,)`` are circles (see :mod:`graspbo.bo.kernel`); default none.
    """

    def __init__(self, x: FloatArray, y: FloatArray, prior: HyperPrior,
                 periodic: BoolArray | None = None) -> None:
        self.n, self.dim = x.shape
        self.prior = prior
        n = self.n
        sq = per_dimension_sq_distances(x, x, periodic)
        self._sq = sq.reshape(self.dim, -1)
        rows, cols = np.tril_indices(n, -1)
        self._sq_below = sq[:, rows, cols]
        self._rhs = np.column_stack([y, np.ones(n)])
        # The bordered matrix [[K, R], [Rᵀ, b I]] with R = [y, 1] (see _whitened): its fixed
        # entries, and the flat positions of the kernel's entries in it. b bounds
        # y'K⁻¹y + 1'K⁻¹1 <= (|y|² + n) / λ_min(K), as λ_min(K) >= the noise variance.
        size = n + 2
        self._template = np.zeros((size, size))
        self._template[n:, :n] = self._rhs.T
        self._template[:n, n:] = self._rhs
        self._template[[n, n + 1], [n, n + 1]] = 2.0 * (float(y @ y) + n) / NOISE_FLOOR
        self._at_below = rows * size + cols
        self._at_above = cols * size + rows
        self._at_diagonal = np.arange(n) * (size + 1)
        self._bounds = prior.bounds(self.dim)
        self._lower, self._upper = self._bounds[:, 0], self._bounds[:, 1]
        loc, scale = prior.locs_scales(self.dim)
        self._prior_loc, self._prior_inv_scale = loc, 1.0 / scale

    def _noise(self, thetas: FloatArray) -> FloatArray:
        if self.prior.learn_noise:
            noise: FloatArray = np.maximum(np.exp(thetas[:, self.dim + 1]), NOISE_FLOOR)
            return noise
        return np.full(len(thetas), self.prior.noise_variance)

    def _whitened(self, thetas: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray] | None:
        """``L⁻¹y``, ``L⁻¹1`` (each ``(c, n)``) and ``log det K`` ``(c,)`` for every row of
        ``thetas (c, n_params)``; ``None`` if any covariance is not positive definite.

        All rows are factorized in one batched Cholesky of the covariance bordered by the
        right-hand sides ``[y, 1]``: the border rows of the factor are ``L⁻¹ [y, 1]``. The
        border's own diagonal block is large enough to keep the bordered matrix positive
        definite whenever the covariance is.
        """
        c, n, d = len(thetas), self.n, self.dim
        signal = np.exp(thetas[:, d])
        s = SQRT5 * np.sqrt(np.exp(-2.0 * thetas[:, :d]) @ self._sq_below)
        k_below = signal[:, None] * np.exp(-s) * (1.0 + s + s * s / 3.0)
        bordered = np.repeat(self._template[None], c, axis=0)
        flat = bordered.reshape(c, -1)
        flat[:, self._at_below] = k_below
        flat[:, self._at_above] = k_below
        flat[:, self._at_diagonal] = (signal + self._noise(thetas))[:, None]
        try:
            factors = np.linalg.cholesky(bordered)
        except np.linalg.LinAlgError:
            return None
        logdet = 2.0 * np.log(factors.reshape(c, -1)[:, self._at_diagonal]).sum(axis=1)
        return factors[:, n, :n], factors[:, n + 1, :n], logdet

    def _profiled(self, thetas: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Log likelihood and GLS mean of every row; ``(-inf, nan)`` where not factorizable."""
        thetas = np.atleast_2d(np.asarray(thetas, dtype=float))
        with np.errstate(over="ignore", invalid="ignore"):
            whitened = self._whitened(thetas)
        if whitened is None:
            if len(thetas) == 1:
                return np.array([-np.inf]), np.array([np.nan])
            parts = [self._profiled(theta[None, :]) for theta in thetas]
            return (np.concatenate([p[0] for p in parts]),
                    np.concatenate([p[1] for p in parts]))
        a_y, a_1, logdet = whitened
        with np.errstate(invalid="ignore", divide="ignore"):
            cross = np.einsum("ci,ci->c", a_y, a_1)
            mean = cross / np.einsum("ci,ci->c", a_1, a_1)
            quad = np.einsum("ci,ci->c", a_y, a_y) - mean * cross
            value = -0.5 * (quad + logdet + self.n * _LOG_2PI)
        finite = np.isfinite(value)  # a non-finite covariance factorizes into NaN
        return np.where(finite, value, -np.inf), np.where(finite, mean, np.nan)

    def values(self, thetas: FloatArray) -> FloatArray:
        """Log marginal likelihood of every row of ``thetas (c, n_params)``, shape ``(c,)``;
        ``-inf`` where the covariance is not positive definite."""
        return self._profiled(thetas)[0]

    def value(self, theta: FloatArray) -> float:
        """Log marginal likelihood; ``-inf`` when the covariance is not positive definite."""
        return float(self.values(theta)[0])

    def value_and_grad(self, theta: FloatArray) -> tuple[float, FloatArray]:
        """Log marginal likelihood and its gradient w.r.t. ``theta``.

        Returns ``(-inf, zeros)`` when the covariance is not positive definite.
        """
        d, n = self.dim, self.n
        inv_l2 = np.exp(-2.0 * theta[:d])
        noise = float(self._noise(theta[None, :])[0])
        s = SQRT5 * np.sqrt(inv_l2 @ self._sq)
        e = np.exp(theta[d]) * np.exp(-s)
        k_signal = e * (1.0 + s + s * s / 3.0)
        slope = e * (5.0 / 3.0) * (1.0 + s)
        k = k_signal.reshape(n, n).copy()
        k.flat[:: n + 1] += noise
        chol, info = lapack.dpotrf(k, lower=1, clean=0, overwrite_a=1)
        if info != 0:
            return -np.inf, np.zeros_like(theta)
        sol, _ = lapack.dpotrs(chol, self._rhs, lower=1)
        kiy, ki1 = sol[:, 0], sol[:, 1]
        mean = kiy.sum() / ki1.sum()
        quad = self._rhs[:, 0] @ kiy - mean * kiy.sum()
        logdet = 2.0 * np.log(np.diagonal(chol)).sum()
        value = float(-0.5 * (quad + logdet + n * _LOG_2PI))
        alpha = kiy - mean * ki1
        k_inv, _ = lapack.dpotrs(chol, np.eye(n), lower=1)
        w = (np.outer(alpha, alpha) - k_inv).ravel()
        grad = np.empty_like(theta)
        grad[:d] = 0.5 * (self._sq @ (w * slope)) * inv_l2
        grad[d] = 0.5 * (w @ k_signal)
        if self.prior.learn_noise:
            grad[d + 1] = 0.5 * noise * np.trace(w.reshape(n, n))
        return value, grad

    def log_posteriors(self, thetas: FloatArray) -> FloatArray:
        """Log likelihood plus log prior of every row of ``thetas (c, n_params)``; ``-inf``
        outside the prior's bounds."""
        thetas = np.atleast_2d(np.asarray(thetas, dtype=float))
        inside = ((thetas >= self._lower) & (thetas <= self._upper)).all(axis=1)
        out = np.full(len(thetas), -np.inf)
        if inside.any():
            z = (thetas[inside] - self._prior_loc) * self._prior_inv_scale
            out[inside] = self.values(thetas[inside]) - 0.5 * np.einsum("cp,cp->c", z, z)
        return out

    def log_posterior(self, theta: FloatArray) -> float:
        """Log likelihood plus log prior; ``-inf`` outside the prior's bounds."""
        return float(self.log_posteriors(theta)[0])

    def profiled_mean(self, theta: FloatArray) -> float:
        """The GLS constant mean ``m̂(theta)``; NaN when the covariance is singular."""
        return float(self._profiled(theta)[1][0])
