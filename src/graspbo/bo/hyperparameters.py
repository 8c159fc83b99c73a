"""GP hyperparameters, their log-space vector layout and their log-normal priors.

The vector ``theta`` that learners work on is ``[log ℓ_1 .. log ℓ_d, log σ², (log σ_n²)]``: ARD
lengthscales on the unit cube, signal variance and, only when the noise is learned, the noise
variance, all in units of the standardized outputs. Each entry has a normal prior in log space
(a log-normal prior on the parameter) and box bounds that keep the covariance well defined.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.bo.constants import DEFAULT_NOISE_VARIANCE, NOISE_FLOOR


@dataclass(frozen=True)
class Hyperparameters:
    """Concrete kernel hyperparameters of one GP."""

    lengthscales: FloatArray
    signal_variance: float
    noise_variance: float


@dataclass(frozen=True)
class HyperPrior:
    """Log-normal priors and bounds of the GP hyperparameters (all defaults stated).

    Parameters
    ----------
    lengthscale_loc_offset
        Prior median of every lengthscale is ``exp(offset) * sqrt(d)`` (default offset
        ``log 0.5``): longer lengthscales in more dimensions, as the typical distance between
        points of the unit cube grows like ``sqrt(d)``.
    lengthscale_scale
        Standard deviation of ``log ℓ`` (default 1.0).
    signal_loc, signal_scale
        Mean and standard deviation of ``log σ²`` (default 0 and 1: unit variance of the
        standardized outputs).
    noise_variance
        Fixed noise variance when the noise is not learned (default 1e-6).
    learn_noise
        Learn ``log σ_n²`` too (default False).
    noise_loc, noise_scale
        Prior of ``log σ_n²`` when learned (default ``log 1e-3`` and 3).
    lengthscale_bounds, signal_bounds, noise_bounds
        Box bounds of the parameters themselves (not of their logs).
    """

    lengthscale_loc_offset: float = float(np.log(0.5))
    lengthscale_scale: float = 1.0
    signal_loc: float = 0.0
    signal_scale: float = 1.0
    noise_variance: float = DEFAULT_NOISE_VARIANCE
    learn_noise: bool = False
    noise_loc: float = float(np.log(1e-3))
    noise_scale: float = 3.0
    lengthscale_bounds: tuple[float, float] = (5e-3, 50.0)
    signal_bounds: tuple[float, float] = (1e-2, 1e2)
    noise_bounds: tuple[float, float] = (NOISE_FLOOR, 1.0)

    def __post_init__(self) -> None:
        for name in ("lengthscale_scale", "signal_scale", "noise_scale"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if not self.noise_variance >= NOISE_FLOOR:
            raise ValueError(
                f"noise_variance must be >= {NOISE_FLOOR} (the noise floor), got "
                f"{self.noise_variance}"
            )
        for name in ("lengthscale_bounds", "signal_bounds", "noise_bounds"):
            lo, hi = getattr(self, name)
            if not 0 < lo < hi:
                raise ValueError(f"{name} must satisfy 0 < low < high, got {(lo, hi)}")
        if self.noise_bounds[0] < NOISE_FLOOR:
            raise ValueError(f"noise_bounds must start at or above the floor {NOISE_FLOOR}")

    def n_params(self, dim: int) -> int:
        """Length of ``theta`` for a ``dim``-dimensional input."""
        return dim + 1 + int(self.learn_noise)

    def locs_scales(self, dim: int) -> tuple[FloatArray, FloatArray]:
        """Means and standard deviations of the normal priors on ``theta``."""
        loc = [self.lengthscale_loc_offset + 0.5 * np.log(dim)] * dim + [self.signal_loc]
        scale = [self.lengthscale_scale] * dim + [self.signal_scale]
        if self.learn_noise:
            loc.append(self.noise_loc)
            scale.append(self.noise_scale)
        return np.array(loc), np.array(scale)

    def bounds(self, dim: int) -> FloatArray:
        """Bounds of ``theta``, shape ``(n_params, 2)``."""
        rows = [np.log(self.lengthscale_bounds)] * dim + [np.log(self.signal_bounds)]
        if self.learn_noise:
            rows.append(np.log(self.noise_bounds))
        return np.array(rows)

    def default_theta(self, dim: int) -> FloatArray:
        """Prior medians, clipped to the bounds: the fallback hyperparameters."""
        loc, _ = self.locs_scales(dim)
        b = self.bounds(dim)
        return np.clip(loc, b[:, 0], b[:, 1])

    def log_density(self, theta: FloatArray) -> float:
        """Log prior density of ``theta`` (up to a constant); ``-inf`` outside the bounds."""
        dim = theta.size - 1 - int(self.learn_noise)
        b = self.bounds(dim)
        if np.any(theta < b[:, 0]) or np.any(theta > b[:, 1]):
            return -np.inf
        loc, scale = self.locs_scales(dim)
        z = (theta - loc) / scale
        return float(-0.5 * np.dot(z, z))

    def grad_log_density(self, theta: FloatArray) -> FloatArray:
        """Gradient of :meth:`log_density` inside the bounds."""
        dim = theta.size - 1 - int(self.learn_noise)
        loc, scale = self.locs_scales(dim)
        return -(theta - loc) / scale**2

    def sample(self, dim: int, size: int, rng: np.random.Generator) -> FloatArray:
        """Prior draws of ``theta``, clipped to the bounds, shape ``(size, n_params)``."""
        loc, scale = self.locs_scales(dim)
        b = self.bounds(dim)
        draws = loc + scale * rng.standard_normal((size, loc.size))
        return np.clip(draws, b[:, 0], b[:, 1])

    def unpack(self, theta: FloatArray) -> Hyperparameters:
        """Turn a ``theta`` vector into concrete :class:`Hyperparameters`."""
        dim = theta.size - 1 - int(self.learn_noise)
        noise = float(np.exp(theta[dim + 1])) if self.learn_noise else self.noise_variance
        return Hyperparameters(
            lengthscales=np.exp(theta[:dim]),
            signal_variance=float(np.exp(theta[dim])),
            noise_variance=max(noise, NOISE_FLOOR),
        )
