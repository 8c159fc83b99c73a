"""Numerical tolerances of the BO engine, each with the reason for its value.

All variances are in the units of the standardized outputs (unit variance of the observed y).
"""

from __future__ import annotations

#: Default observation-noise variance: tiny, for deterministic or nearly deterministic objectives;
#: it also keeps the covariance of duplicated points positive definite.
DEFAULT_NOISE_VARIANCE = 1e-6

#: Lower bound on any noise variance, learned or given, so the covariance is never singular.
NOISE_FLOOR = 1e-9

#: First jitter (relative to the signal variance) tried when a Cholesky factorization fails.
JITTER_START = 1e-10

#: Largest jitter tried before the fit falls back to the default hyperparameters.
JITTER_MAX = 1e-2

#: Smallest posterior variance used by the acquisitions; below it the standard deviation would
#: only carry round-off (the variance is a difference of two numbers of order one).
MIN_POSTERIOR_VARIANCE = 1e-14

#: Two unit-cube points closer than this in every coordinate count as the same point.
DUPLICATE_TOLERANCE = 1e-9

#: Relative tolerance when checking that a point lies inside the box (absorbs unit round trips).
BOUNDS_TOLERANCE = 1e-9

#: Standard deviation below which observed y counts as constant (standardization then only
#: subtracts the mean).
CONSTANT_Y_STD = 1e-12
