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
from graspbo.bo.unscented import UnscentedTransform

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


def _log_ei(post: Posterior, best: float) -> FloatArray:
    """Per-sample log-EI over ``best``, shape ``(m, q)``."""
    std = _std(post)
    per_sample: FloatArray = np.log(std) + log_h((post.mean - best) / std)
    return per_sample


def _log_ei_and_grad(post: Posterior, best: float) -> tuple[FloatArray, FloatArray]:
    """Per-sample log-EI ``(m, q)`` and its input gradient ``(m, q, d)``."""
    std, std_grad, mean_grad = _std_and_grads(post)
    z = (post.mean - best) / std
    per_sample = np.log(std) + log_h(z)
    z_grad = (mean_grad - z[:, :, None] * std_grad) / std[:, :, None]
    per_sample_grad: FloatArray = (std_grad / std[:, :, None]
                                   + log_h_derivative(z)[:, :, None] * z_grad)
    return per_sample, per_sample_grad


def _log_mean(terms: FloatArray, count: int) -> FloatArray:
    """``log((1/count) Σ_k exp(terms_k))`` over axis 0 of ``terms (k, q)``."""
    value: FloatArray = _logsumexp0(terms) - np.log(count)
    return value


def _log_mean_and_grad(
    terms: FloatArray, terms_grad: FloatArray, count: int
) -> tuple[FloatArray, FloatArray]:
    """:func:`_log_mean` ``(q,)`` and its gradient ``(q, d)`` from the terms' ``(k, q, d)``."""
    total = _logsumexp0(terms)
    weights = np.exp(terms - total)
    grad: FloatArray = np.einsum("mq,mqd->qd", weights, terms_grad)
    value: FloatArray = total - np.log(count)
    return value, grad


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
        per_sample = _log_ei(self.gp.predict(u), self.best)
        return _log_mean(per_sample, per_sample.shape[0])

    def screened(self, candidates: FloatArray) -> FloatArray:
        """Values at the global stage's many ``candidates (k, d)``: plainly its values."""
        return self(candidates)

    def value_and_grad(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values ``(q,)`` and gradients ``(q, d)`` at ``u (q, d)``."""
        per_sample, per_sample_grad = _log_ei_and_grad(self.gp.predict(u, gradient=True),
                                                       self.best)
        return _log_mean_and_grad(per_sample, per_sample_grad, per_sample.shape[0])


class UnscentedExpectedImprovement:
    """Log of the unscented, sample-averaged Expected Improvement (Nogueira et al. 2016).

    ``log((1/m) Σ_j Σ_i w_i EI_j(u^i))`` over the sigma points ``u^i`` and weights ``w_i`` of
    ``transform`` and the GP's ``m`` hyperparameter samples, as one log-sum-exp of the terms
    ``log w_i + log EI_j(u^i)``. Sigma points that leave the unit cube are clipped to it, so
    the gradient has no contribution from a clipped coordinate. All ``(2d + 1) q`` sigma
    points go to one GP prediction.
    """

    def __init__(self, gp: GaussianProcess, best: float, transform: UnscentedTransform) -> None:
        self.gp = gp
        self.best = float(best)
        self.transform = transform

    def _terms(self, per_point: FloatArray, q: int) -> FloatArray:
        """``log w_i + log EI_j(u^i)`` from per-sample log-EI ``(m, s q)``, as ``(m s, q)``."""
        m, s = per_point.shape[0], self.transform.n_points
        terms: FloatArray = (per_point.reshape(m, s, q)
                             + self.transform.log_weights[None, :, None]).reshape(m * s, q)
        return terms

    def __call__(self, u: FloatArray) -> FloatArray:
        """Values at ``u (q, d)``, shape ``(q,)``."""
        points, _ = self.transform.sigma_points(u)
        s, q, dim = points.shape
        per_point = _log_ei(self.gp.predict(points.reshape(s * q, dim)), self.best)
        return _log_mean(self._terms(per_point, q), per_point.shape[0])

    def screened(self, candidates: FloatArray) -> FloatArray:
        """Values at many ``candidates (k, d)`` for about twice the cost of a plain EI.

        The ``k // (2d + 1)`` candidates of highest log-EI at the point itself (over the same
        ``best``) get their unscented value, the others ``-inf``. Since ``UEI(u) >= w_0 EI(u)``,
        the points of high EI are among them; the acquisition maximizer uses this for its
        global stage, so the ``2d + 1`` sigma points do not multiply that stage's cost.
        """
        centre = _log_mean(_log_ei(self.gp.predict(candidates), self.best), self.gp.n_members)
        n_keep = max(1, len(candidates) // self.transform.n_points)
        keep = np.argsort(-centre, kind="stable")[:n_keep]
        values = np.full(len(candidates), -np.inf)
        values[keep] = self(candidates[keep])
        return values

    def value_and_grad(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values ``(q,)`` and gradients ``(q, d)`` at ``u (q, d)``."""
        points, free = self.transform.sigma_points(u)
        s, q, dim = points.shape
        post = self.gp.predict(points.reshape(s * q, dim), gradient=True)
        per_point, per_point_grad = _log_ei_and_grad(post, self.best)
        m = per_point.shape[0]
        terms_grad = (per_point_grad.reshape(m, s, q, dim) * free[None]).reshape(m * s, q, dim)
        return _log_mean_and_grad(self._terms(per_point, q), terms_grad, m)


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

    def screened(self, candidates: FloatArray) -> FloatArray:
        """Values at the global stage's many ``candidates (k, d)``: plainly its values."""
        return self(candidates)

    def value_and_grad(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values ``(q,)`` and gradients ``(q, d)`` at ``u (q, d)``."""
        post = self.gp.predict(u, gradient=True)
        std, std_grad, mean_grad = _std_and_grads(post)
        value: FloatArray = np.mean(post.mean + self.beta * std, axis=0)
        grad: FloatArray = np.mean(mean_grad + self.beta * std_grad, axis=0)
        return value, grad


Acquisition = LogExpectedImprovement | UnscentedExpectedImprovement | UpperConfidenceBound
