"""GP regression on the unit cube: a stack of m GPs sharing data, one per hyperparameter sample.

Each member has a Matérn 5/2 ARD kernel, a constant mean (its GLS estimate for that member's
hyperparameters) and Gaussian noise. The posterior of the latent function (noise excluded) and
its input gradients are computed for all members and many query points in a few batched array
operations.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from graspbo.arrays import BoolArray, FloatArray
from graspbo.bo.constants import JITTER_MAX, JITTER_START
from graspbo.bo.hyperparameters import Hyperparameters, HyperPrior
from graspbo.bo.kernel import (
    embed_periodic,
    embed_scales,
    matern52,
    matern52_and_slope,
    scaled_sq_distances,
    squares_and_half_slopes,
)


class GPFitWarning(RuntimeWarning):
    """A GP could not be factorized with the requested hyperparameters; defaults were used."""


class GPFitError(RuntimeError):
    """Not even the default hyperparameters gave a positive-definite covariance."""


@dataclass(frozen=True)
class Posterior:
    """Latent posterior at ``q`` query points for ``m`` GP members.

    ``mean`` and ``variance`` have shape ``(m, q)``; the gradients w.r.t. the (unit-cube) input,
    when requested, ``(m, q, d)``.
    """

    mean: FloatArray
    variance: FloatArray
    mean_grad: FloatArray | None = None
    variance_grad: FloatArray | None = None


def _cholesky_with_jitter(k: FloatArray, signal: float) -> tuple[FloatArray, float] | None:
    """Lower Cholesky factor of ``k``, adding diagonal jitter ×10 at a time until it works."""
    jitter = 0.0
    while True:
        a = k.copy()
        a.flat[:: k.shape[0] + 1] += jitter
        chol, info = lapack.dpotrf(a, lower=1, clean=1, overwrite_a=1)
        if info == 0:
            return chol, jitter
        jitter = JITTER_START * signal if jitter == 0.0 else 10.0 * jitter
        if jitter > JITTER_MAX * signal:
            return None


@dataclass(frozen=True)
class _Member:
    hyper: Hyperparameters
    mean: float
    alpha: FloatArray
    chol_inv: FloatArray
    jitter: float


class GaussianProcess:
    """A stack of GPs on the same data, one per hyperparameter vector.

    Parameters
    ----------
    x
        Inputs on the unit cube, shape ``(n, d)``, ``n >= 1``.
    y
        Standardized outputs, shape ``(n,)``.
    thetas
        Hyperparameter vectors (layout of :class:`HyperPrior`), shape ``(m, n_params)``.
    prior
        Gives the vector layout and the fallback (default) hyperparameters.
    periodic
        Which coordinates ``(d,)`` are circles (0 and 1 the same point; see
        :mod:`graspbo.bo.kernel`); default none. Queries may then lie outside ``[0, 1]`` in
        those coordinates.

    Notes
    -----
    A covariance that is not positive definite is retried with growing diagonal jitter (from
    ``JITTER_START`` to ``JITTER_MAX`` times the signal variance); if that fails the member uses
    the prior's default hyperparameters and a :class:`GPFitWarning` is issued.
    """

    def __init__(
        self, x: FloatArray, y: FloatArray, thetas: FloatArray, prior: HyperPrior,
        periodic: BoolArray | None = None,
    ) -> None:
        self.x = np.asarray(x, dtype=float)
        self.periodic = None if periodic is None or not np.any(periodic) else np.asarray(
            periodic, dtype=bool)
        self.y = np.asarray(y, dtype=float)
        thetas = np.atleast_2d(np.asarray(thetas, dtype=float))
        self.prior = prior
        members = [self._fit_member(theta) for theta in thetas]
        self.thetas = thetas
        self.hypers = [m.hyper for m in members]
        self.jitters = np.array([m.jitter for m in members])
        self.means = np.array([m.mean for m in members])
        self._alpha = np.stack([m.alpha for m in members])
        self._chol_inv = np.stack([m.chol_inv for m in members])
        self._inv_l2 = np.stack([1.0 / m.hyper.lengthscales**2 for m in members])
        self._signal = np.array([m.hyper.signal_variance for m in members])
        self._root_inv_l2 = np.sqrt(embed_scales(self._inv_l2, self.periodic))
        scaled = embed_periodic(self.x, self.periodic)[None, :, :] * self._root_inv_l2[:, None, :]
        self._x_scaled = scaled
        self._x_scaled_sq = np.einsum("mnd,mnd->mn", scaled, scaled)

    @property
    def n_members(self) -> int:
        """Number of hyperparameter samples ``m``."""
        return len(self.hypers)

    def _fit_member(self, theta: FloatArray) -> _Member:
        with np.errstate(over="ignore"):
            hyper = self.prior.unpack(theta)
        member = self._try_fit(hyper)
        if member is None:
            warnings.warn(
                "GP covariance not positive definite even with jitter "
                f"{JITTER_MAX:g}×signal; using the default hyperparameters",
                GPFitWarning,
                stacklevel=3,
            )
            hyper = self.prior.unpack(self.prior.default_theta(self.x.shape[1]))
            member = self._try_fit(hyper)
            if member is None:
                raise GPFitError(
                    "the GP covariance is singular even with the default hyperparameters; "
                    "check the data for NaN or extreme values"
                )
        return member

    def _try_fit(self, hyper: Hyperparameters) -> _Member | None:
        n = self.x.shape[0]
        k = matern52(scaled_sq_distances(self.x, self.x, hyper.lengthscales, self.periodic),
                     hyper.signal_variance)
        k.flat[:: n + 1] += hyper.noise_variance
        if not np.all(np.isfinite(k)):
            return None
        factored = _cholesky_with_jitter(k, hyper.signal_variance)
        if factored is None:
            return None
        chol, jitter = factored
        chol_inv, info = lapack.dtrtri(chol, lower=1)
        if info != 0:
            return None
        ones_w = chol_inv @ np.ones(n)
        y_w = chol_inv @ self.y
        mean = float(ones_w @ y_w / (ones_w @ ones_w))
        alpha = chol_inv.T @ (y_w - mean * ones_w)
        if not (np.isfinite(mean) and np.all(np.isfinite(alpha))):
            return None
        return _Member(hyper=hyper, mean=mean, alpha=alpha, chol_inv=chol_inv, jitter=jitter)

    def _cross_r2(self, u: FloatArray) -> FloatArray:
        """Scaled squared distances ``(m, q, n)`` by the Gram identity (no ``(q, n, d)`` temp)."""
        us = embed_periodic(u, self.periodic)[None, :, :] * self._root_inv_l2[:, None, :]
        r2 = (
            np.einsum("mqd,mqd->mq", us, us)[:, :, None]
            + self._x_scaled_sq[:, None, :]
            - 2.0 * np.matmul(us, self._x_scaled.transpose(0, 2, 1))
        )
        clipped: FloatArray = np.maximum(r2, 0.0)
        return clipped

    def predict(self, u: FloatArray, *, gradient: bool = False) -> Posterior:
        """Latent posterior mean and variance at unit-cube points ``u (q, d)``.

        With ``gradient=True`` also their derivatives w.r.t. ``u`` (exact differences, no Gram
        identity; meant for the few points of a local search).
        """
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if gradient:
            diff = u[:, None, :] - self.x[None, :, :]  # Δ, (q, n, d)
            squares, slopes = squares_and_half_slopes(diff, self.periodic)  # Δ², Δ if plain
            r2 = np.matmul(squares, self._inv_l2.T).transpose(2, 0, 1)  # (m, q, n)
            k, slope = matern52_and_slope(r2, self._signal[:, None, None])
        else:
            k = matern52(self._cross_r2(u), self._signal[:, None, None])
        mean = self.means[:, None] + np.einsum("mqn,mn->mq", k, self._alpha)
        v = np.matmul(k, self._chol_inv.transpose(0, 2, 1))  # L⁻¹k*, (m, q, n)
        variance = self._signal[:, None] - np.einsum("mqn,mqn->mq", v, v)
        if not gradient:
            return Posterior(mean=mean, variance=variance)
        w = np.matmul(v, self._chol_inv)  # K⁻¹k*, (m, q, n)
        # ∂k/∂u = -g Δ/ℓ²: both gradients are sums over the data of g-weighted differences,
        # taken for all members at once per query point: (q, 2m, n) @ (q, n, d)
        m = self.n_members
        weights = np.concatenate([-slope * self._alpha[:, None, :], 2.0 * slope * w], axis=0)
        sums = np.matmul(weights.transpose(1, 0, 2), slopes).transpose(1, 0, 2)  # (2m, q, d)
        mean_grad = sums[:m] * self._inv_l2[:, None, :]
        variance_grad = sums[m:] * self._inv_l2[:, None, :]
        return Posterior(mean, variance, mean_grad, variance_grad)
