"""BoTorch's standard loop as an ask/tell optimizer: SingleTaskGP + LogEI via optimize_acqf."""

from __future__ import annotations

import warnings

import numpy as np

#: ``optimize_acqf`` settings: the values of BoTorch's tutorials for a few dimensions.
NUM_RESTARTS = 10
RAW_SAMPLES = 512


class BoTorchOptimizer:
    """Scrambled Sobol initial design, then SingleTaskGP (ML-II fit) and analytic LogEI.

    Double precision and one torch thread. The model is BoTorch's default ``SingleTaskGP``
    (standardized outcomes, its default kernel and priors), fitted with ``fit_gpytorch_mll``;
    the acquisition is ``LogExpectedImprovement`` with the best observed value as incumbent,
    maximized over [0, 1]^d by ``optimize_acqf`` (``num_restarts=10, raw_samples=512``). The
    random start points of ``optimize_acqf`` come from torch's generator, seeded from
    ``(seed, n)`` inside ``torch.random.fork_rng`` so the global state is left as it was.

    Parameters
    ----------
    dim : int
        Dimension of the search space.
    seed : int
        Seed of the Sobol design and of the acquisition search.
    n_init : int
        Initial-design size, default 20.
    """

    def __init__(self, dim: int, *, seed: int, n_init: int = 20) -> None:
        import torch
        from torch.quasirandom import SobolEngine

        torch.set_num_threads(1)
        self._torch = torch
        self._dim, self._seed, self._n_init = dim, int(seed), int(n_init)
        engine = SobolEngine(dim, scramble=True, seed=self._seed)
        self._design = engine.draw(self._n_init, dtype=torch.float64).numpy()
        self._x: list[np.ndarray] = []
        self._y: list[float] = []

    def ask(self) -> np.ndarray:
        """The next design point, or the maximizer of LogEI under the fitted GP."""
        n = len(self._y)
        if n < self._n_init:
            return self._design[n].copy()
        return self._propose(n)

    def _propose(self, n: int) -> np.ndarray:
        torch = self._torch
        from botorch.acquisition import LogExpectedImprovement
        from botorch.fit import fit_gpytorch_mll
        from botorch.models import SingleTaskGP
        from botorch.models.transforms.outcome import Standardize
        from botorch.optim import optimize_acqf
        from gpytorch.mlls import ExactMarginalLogLikelihood

        train_x = torch.tensor(np.array(self._x), dtype=torch.float64)
        train_y = torch.tensor(self._y, dtype=torch.float64).unsqueeze(-1)
        bounds = torch.stack([torch.zeros(self._dim), torch.ones(self._dim)]).to(torch.float64)
        with torch.random.fork_rng():
            torch.manual_seed(self._seed * 100_003 + n)
            with warnings.catch_warnings():
                # A constant or nearly constant y (all-zero designs happen on the grasp
                # problem) makes gpytorch warn about the fit; the loop carries on either way.
                warnings.simplefilter("ignore")
                model = SingleTaskGP(train_x, train_y, outcome_transform=Standardize(m=1))
                fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
                acquisition = LogExpectedImprovement(model, best_f=train_y.max())
                candidate, _ = optimize_acqf(acquisition, bounds=bounds, q=1,
                                             num_restarts=NUM_RESTARTS, raw_samples=RAW_SAMPLES)
        return candidate.detach().numpy().reshape(-1).clip(0.0, 1.0)

    def tell(self, u: np.ndarray, y: float) -> None:
        """Add the observation."""
        self._x.append(np.asarray(u, dtype=float).copy())
        self._y.append(float(y))
