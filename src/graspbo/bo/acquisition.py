"""Acquisition functions for maximization, averaged over the GP's hyperparameter samples.

Every acquisition maps unit-cube points ``u (q, d)`` to values ``(q,)`` and, on request, their
gradients ``(q, d)``. Larger is better.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erfcx, log_ndtr, ndtr

from graspbo.arrays import FloatArray
from graspbo.bo.constants import MIN_POSTERIOR_VARIANCE
from graspbo.bo.gp import GaussianProcess, Posterior

_LOG_SQRT_2PI = 0.5 * float(np.log(2.0 * np.pi))
_SQRT_HALF_PI = float(np.sqrt(0.5 * np.pi))
_SQRT_HALF = float(np.sqrt(0.5))
_TAIL = -100.0  # below: asymptotic series for log h (its truncation error ~1e-13 here)


def log_h(z: FloatArray) -> FloatArray:
    """``log(φ(z) + z Φ(z))``, the log of EI for unit σ, accurate for every finite ``z``.

    Three branches: direct evaluation for ``z > -1``; ``log φ(z) + log(1 - |z| R(|z|))`` with
    the Mills ratio ``R(x) = √(π/2) erfcx(x/√2)`` down to ``z = -100``; below, the asymptotic
    series ``1 - x R(x) = x⁻² (1 - 3x⁻² + 15x⁻⁴ - 105x⁻⁶ + …)``.
    """
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    upper = z > -1.0
    tail = z <= _TAIL
    middle = ~upper & ~tail
    zu = z[upper]
    out[upper] = np.log(np.exp(-0.5 * zu * zu - _LOG_SQRT_2PI) + zu * ndtr(zu))
    xm = -z[middle]
    out[middle] = (-0.5 * xm * xm - _LOG_SQRT_2PI
                   + np.log1p(-xm * _SQRT_HALF_PI * erfcx(xm * _SQRT_HALF)))
    xt = -z[tail]
    inv2 = 1.0 / (xt * xt)
    series = 1.0 + inv2 * (-3.0 + inv2 * (15.0 - 105.0 * inv2))
    out[tail] = -0.5 * xt * xt - _LOG_SQRT_2PI - 2.0 * np.log(xt) + np.log(series)
    return out


def log_h_derivative(z: FloatArray) -> FloatArray:
    """``d log h / dz = Φ(z) / h(z)``, accurate for every finite ``z``.

    For ``z > -1`` it is ``exp(log Φ(z) - log h(z))``; below, with ``x = -z`` and the Mills
    ratio ``R``, ``R(x) / (1 - x R(x))``, and in the far tail ``x² R(x) / series`` with the
    series of :func:`log_h`, so no difference of huge logs is formed.
    """
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    upper = z > -1.0
    tail = z <= _TAIL
    middle = ~upper & ~tail
    zu = z[upper]
    out[upper] = np.exp(log_ndtr(zu) - log_h(zu))
    xm = -z[middle]
    mills = _SQRT_HALF_PI * erfcx(xm * _SQRT_HALF)
    out[middle] = mills / (1.0 - xm * mills)
    xt = -z[tail]
    inv2 = 1.0 / (xt * xt)
    series = 1.0 + inv2 * (-3.0 + inv2 * (15.0 - 105.0 * inv2))
    out[tail] = xt * xt * _SQRT_HALF_PI * erfcx(xt * _SQRT_HALF) / series
    return out


def _logsumexp0(a: FloatArray) -> FloatArray:
    """``log Σ exp(a)`` over axis 0 (a lean version for the hot path; ``a`` is finite)."""
    top = a.max(axis=0)
    total: FloatArray = top + np.log(np.exp(a - top).sum(axis=0))
    return total


def _std(post: Posterior) -> FloatArray:
    var = np.maximum(post.variance, MIN_POSTERIOR_VARIANCE)
    return np.sqrt(var)


def _std_and_grads(post: Posterior) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``std``, its gradient and the mean's gradient of a posterior predicted with gradients."""
    if post.mean_grad is None or post.variance_grad is None:
        raise ValueError("the posterior was predicted without gradient=True")
    std = _std(post)
    clipped = post.variance <= MIN_POSTERIOR_VARIANCE
    std_grad = post.variance_grad / (2.0 * std[:, :, None])
    std_grad[clipped] = 0.0
    return std, std_grad, post.mean_grad


class LogExpectedImprovement:
    """Log of the sample-averaged Expected Improvement over ``best`` (paper, Eq. 3).

    ``log((1/m) Σ_i EI_i(u))`` with ``EI_i = σ_i h((μ_i - best)/σ_i)``, evaluated as a
    log-sum-exp of per-sample log-EI so it never underflows and stays differentiable far from
    any improvement.
    """

    def __init__(self, gp: GaussianProcess, best: float) -> None:
        self.gp = gp
        self.best = float(best)

    def __call__(self, u: FloatArray) -> FloatArray:
        """Values at ``u (q, d)``, shape ``(q,)``."""
        post = self.gp.predict(u)
        std = _std(post)
        per_sample = np.log(std) + log_h((post.mean - self.best) / std)
        value: FloatArray = _logsumexp0(per_sample) - np.log(per_sample.shape[0])
        return value

    def value_and_grad(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values ``(q,)`` and gradients ``(q, d)`` at ``u (q, d)``."""
        post = self.gp.predict(u, gradient=True)
        std, std_grad, mean_grad = _std_and_grads(post)
        z = (post.mean - self.best) / std
        lh = log_h(z)
        per_sample = np.log(std) + lh
        z_grad = (mean_grad - z[:, :, None] * std_grad) / std[:, :, None]
        per_sample_grad = (std_grad / std[:, :, None]
                           + log_h_derivative(z)[:, :, None] * z_grad)
        total = _logsumexp0(per_sample)
        weights = np.exp(per_sample - total)
        value = total - np.log(per_sample.shape[0])
        grad: FloatArray = np.einsum("mq,mqd->qd", weights, per_sample_grad)
        return value, grad


class UpperConfidenceBound:
    """Sample-averaged optimistic bound ``(1/m) Σ_i (μ_i + β σ_i)``.

    For maximization this is UCB; for a minimized objective (negated internally) it is LCB.
    """

    def __init__(self, gp: GaussianProcess, beta: float = 2.0) -> None:
        if not beta >= 0:
            raise ValueError(f"beta must be non-negative, got {beta}")
        self.gp = gp
        self.beta = float(beta)

    def __call__(self, u: FloatArray) -> FloatArray:
        """Values at ``u (q, d)``, shape ``(q,)``."""
        post = self.gp.predict(u)
        std = _std(post)
        value: FloatArray = np.mean(post.mean + self.beta * std, axis=0)
        return value

    def value_and_grad(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values ``(q,)`` and gradients ``(q, d)`` at ``u (q, d)``."""
        post = self.gp.predict(u, gradient=True)
        std, std_grad, mean_grad = _std_and_grads(post)
        value: FloatArray = np.mean(post.mean + self.beta * std, axis=0)
        grad: FloatArray = np.mean(mean_grad + self.beta * std_grad, axis=0)
        return value, grad


Acquisition = LogExpectedImprovement | UpperConfidenceBound
