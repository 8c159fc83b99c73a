"""A check shared by the GP tests: posterior gradients against central differences."""

from __future__ import annotations

import numpy as np

from graspbo.bo.gp import GaussianProcess


def assert_posterior_gradients_match_differences(gp: GaussianProcess, u: np.ndarray,
                                                 h: float = 1e-6) -> None:
    """The mean and variance gradients of ``gp`` at ``u (q, d)`` equal central differences."""
    post = gp.predict(u, gradient=True)
    for k in range(u.shape[1]):
        step = np.eye(u.shape[1])[k] * h
        hi, lo = gp.predict(u + step), gp.predict(u - step)
        np.testing.assert_allclose(post.mean_grad[:, :, k], (hi.mean - lo.mean) / (2 * h),
                                   rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(post.variance_grad[:, :, k],
                                   (hi.variance - lo.variance) / (2 * h), rtol=1e-5, atol=1e-6)
