"""Log marginal likelihood of the GP and its gradient, for the hyperparameter learners.

The constant mean is profiled out: for each ``theta`` it takes its generalized-least-squares
value ``m̂ = 1ᵀK⁻¹y / 1ᵀK⁻¹1``, the maximizer of the likelihood over the mean. By the envelope
theorem the gradient of the profiled likelihood is the partial gradient at fixed ``m̂``.
Per-dimension squared distances are computed once per data set, so one evaluation costs a kernel
combination, a Cholesky factorization and two triangular solves.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from graspbo.arrays import FloatArray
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
    """

    def __init__(self, x: FloatArray, y: FloatArray, prior: HyperPrior) -> None:
        self.n, self.dim = x.shape
        self.prior = prior
        self._sq = per_dimension_sq_distances(x, x).reshape(self.dim, -1)
        self._rhs = np.column_stack([y, np.ones(self.n)])
        self._bounds = prior.bounds(self.dim)
        self._lower, self._upper = self._bounds[:, 0], self._bounds[:, 1]
        loc, scale = prior.locs_scales(self.dim)
        self._prior_loc, self._prior_inv_scale = loc, 1.0 / scale

    def _covariance(self, theta: FloatArray) -> tuple[FloatArray, FloatArray, float, float]:
        d = self.dim
        inv_l2 = np.exp(-2.0 * theta[:d])
        signal = float(np.exp(theta[d]))
        if self.prior.learn_noise:
            noise = max(float(np.exp(theta[d + 1])), NOISE_FLOOR)
        else:
            noise = self.prior.noise_variance
        s = SQRT5 * np.sqrt(inv_l2 @ self._sq)
        e = signal * np.exp(-s)
        return e, s, signal, noise

    def _solve(self, k: FloatArray) -> tuple[FloatArray, FloatArray] | None:
        chol, info = lapack.dpotrf(k, lower=1, clean=0, overwrite_a=1)
        if info != 0:
            return None
        sol, _ = lapack.dpotrs(chol, self._rhs, lower=1)
        return chol, sol

    def value(self, theta: FloatArray) -> float:
        """Log marginal likelihood; ``-inf`` when the covariance is not positive definite."""
        e, s, _, noise = self._covariance(theta)
        k = (e * (1.0 + s + s * s / 3.0)).reshape(self.n, self.n)
        k.flat[:: self.n + 1] += noise
        solved = self._solve(k)
        if solved is None:
            return -np.inf
        chol, sol = solved
        return self._from_solution(chol, sol)[0]

    def _from_solution(self, chol: FloatArray, sol: FloatArray) -> tuple[float, float]:
        kiy, ki1 = sol[:, 0], sol[:, 1]
        mean = kiy.sum() / ki1.sum()
        quad = self._rhs[:, 0] @ kiy - mean * kiy.sum()
        logdet = 2.0 * np.log(np.diagonal(chol)).sum()
        return float(-0.5 * (quad + logdet + self.n * _LOG_2PI)), float(mean)

    def value_and_grad(self, theta: FloatArray) -> tuple[float, FloatArray]:
        """Log marginal likelihood and its gradient w.r.t. ``theta``.

        Returns ``(-inf, zeros)`` when the covariance is not positive definite.
        """
        d, n = self.dim, self.n
        e, s, _, noise = self._covariance(theta)
        k_signal = e * (1.0 + s + s * s / 3.0)
        slope = e * (5.0 / 3.0) * (1.0 + s)
        k = k_signal.reshape(n, n).copy()
        k.flat[:: n + 1] += noise
        solved = self._solve(k)
        if solved is None:
            return -np.inf, np.zeros_like(theta)
        chol, sol = solved
        value, mean = self._from_solution(chol, sol)
        alpha = sol[:, 0] - mean * sol[:, 1]
        k_inv, _ = lapack.dpotrs(chol, np.eye(n), lower=1)
        w = (np.outer(alpha, alpha) - k_inv).ravel()
        grad = np.empty_like(theta)
        inv_l2 = np.exp(-2.0 * theta[:d])
        grad[:d] = 0.5 * (self._sq @ (w * slope)) * inv_l2
        grad[d] = 0.5 * (w @ k_signal)
        if self.prior.learn_noise:
            grad[d + 1] = 0.5 * noise * np.trace(w.reshape(n, n))
        return value, grad

    def log_posterior(self, theta: FloatArray) -> float:
        """Log likelihood plus log prior; ``-inf`` outside the prior's bounds."""
        if (theta < self._lower).any() or (theta > self._upper).any():
            return -np.inf
        z = (theta - self._prior_loc) * self._prior_inv_scale
        return self.value(theta) - 0.5 * float(z @ z)

    def profiled_mean(self, theta: FloatArray) -> float:
        """The GLS constant mean ``m̂(theta)``; NaN when the covariance is singular."""
        e, s, _, noise = self._covariance(theta)
        k = (e * (1.0 + s + s * s / 3.0)).reshape(self.n, self.n)
        k.flat[:: self.n + 1] += noise
        solved = self._solve(k)
        return float("nan") if solved is None else self._from_solution(*solved)[1]
