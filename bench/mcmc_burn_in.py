"""Benchmark of the hyperparameter chains' burn-in: how many slice-sampling sweeps from the MAP
estimate until an ensemble of chains looks like the posterior.

The first model ask of a run (n = 20 observations) spends most of its time on the chains'
cold start: the MAP estimate, then ``burn_in`` sweeps of every chain from it (the default
:class:`graspbo.bo.learners.SliceSamplingLearner`). This bench asks whether fewer sweeps would
do. On data sets of the step-latency table of ``bench/bo_engine.py`` (the first 20 points of a
seeded scrambled Sobol sequence on [0, 1]^d with their values of the maximized -Hartmann,
d = 4 and 5, standardized), it draws a reference posterior sample (200 chains, 60 sweeps from
the MAP) and then 400 chains after k sweeps from two starts: the MAP itself (what the learner
does) and draws from the Laplace approximation at the MAP (the Gaussian of the log posterior's
finite-difference Hessian there, clipped to the prior's bounds). For each parameter it reports
the bias of the chains' mean and the ratio of their standard deviation to the reference's, in
units of the reference standard deviation: the median and the worst over parameters and data
sets. Two independent samples of this size differ by about 0.06 in the median bias, so a
median near 0.06 and a standard-deviation ratio near 1 are as close as the bench can tell.

Run: ``python bench/mcmc_burn_in.py [--datasets 20] [--output FILE]``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from grasp_peers.machine import machine_description, source_revision  # noqa: E402
from graspbo.bo.design import sobol_points  # noqa: E402
from graspbo.bo.hyperparameters import HyperPrior  # noqa: E402
from graspbo.bo.learners import SliceSamplingLearner, optimize_hyperparameters  # noqa: E402
from graspbo.bo.likelihood import MarginalLikelihood  # noqa: E402
from graspbo.bo.slice_sampler import slice_sweep  # noqa: E402
from graspbo.bo.testfunctions import hartmann  # noqa: E402

#: Observations of the data sets: the first model ask of a run.
N_OBSERVATIONS = 20
#: Sweeps after which the chains are compared with the reference.
SWEEPS = (0, 1, 2, 3, 5, 10, 20)
#: Chains and sweeps of the reference sample, and chains of each compared ensemble.
REFERENCE_CHAINS, REFERENCE_SWEEPS, CHAINS = 200, 60, 400
#: Finite-difference step of the Laplace approximation's Hessian (in log-hyperparameter units).
HESSIAN_STEP = 1e-4


def dataset(dim: int, repeat: int) -> MarginalLikelihood:
    """The likelihood of the ``repeat``-th data set of ``bench/bo_engine.py``'s latency table
    (its seed ``10_000 + repeat``), values standardized."""
    u = sobol_points(dim, N_OBSERVATIONS, np.random.default_rng(10_000 + repeat))
    y = np.array([-hartmann(point) for point in u])
    return MarginalLikelihood(u, (y - y.mean()) / y.std(), HyperPrior())


def sweep(likelihood: MarginalLikelihood, states: np.ndarray, sweeps: int,
          rng: np.random.Generator) -> np.ndarray:
    """``states`` after ``sweeps`` slice sweeps of every chain (the learner's widths)."""
    bounds = likelihood.prior.bounds(likelihood.dim)
    widths = np.full(len(bounds), SliceSamplingLearner().width)
    log_p = likelihood.log_posteriors(states)
    for _ in range(sweeps):
        states, log_p = slice_sweep(likelihood.log_posteriors, states, log_p, rng,
                                    widths=widths, lower=bounds[:, 0], upper=bounds[:, 1])
    return states


def laplace_starts(likelihood: MarginalLikelihood, mode: np.ndarray, count: int,
                   rng: np.random.Generator) -> np.ndarray:
    """``count`` draws of the Laplace approximation at ``mode``, clipped to the bounds; a draw
    of zero posterior density is replaced by the mode."""
    prior = likelihood.prior

    def gradient(theta: np.ndarray) -> np.ndarray:
        grad: np.ndarray = likelihood.value_and_grad(theta)[1] + prior.grad_log_density(theta)
        return grad

    steps = np.eye(mode.size) * HESSIAN_STEP
    hessian = np.array([(gradient(mode + step) - gradient(mode - step)) / (2 * HESSIAN_STEP)
                        for step in steps])
    curvature, axes = np.linalg.eigh(-(hessian + hessian.T) / 2)
    root = axes * (1.0 / np.sqrt(np.maximum(curvature, 1e-6)))
    bounds = prior.bounds(likelihood.dim)
    starts = np.clip(mode + rng.standard_normal((count, mode.size)) @ root.T,
                     bounds[:, 0], bounds[:, 1])
    starts[~np.isfinite(likelihood.log_posteriors(starts))] = mode
    return starts


def discrepancies(dim: int, datasets: int) -> dict[tuple[str, int], np.ndarray]:
    """Per start and sweep count, the rows ``(datasets, 2 * n_params)``: each parameter's
    absolute mean bias, then its standard-deviation ratio, against the reference."""
    found: dict[tuple[str, int], list[np.ndarray]] = {}
    for repeat in range(datasets):
        likelihood = dataset(dim, repeat)
        rng = np.random.default_rng(repeat)
        mode = optimize_hyperparameters(likelihood, rng, use_prior=True,
                                        n_starts=SliceSamplingLearner().map_starts)
        reference = sweep(likelihood, np.tile(mode, (REFERENCE_CHAINS, 1)), REFERENCE_SWEEPS,
                          rng)
        centre, spread = reference.mean(axis=0), reference.std(axis=0)
        starts = {"MAP": np.tile(mode, (CHAINS, 1)),
                  "Laplace": laplace_starts(likelihood, mode, CHAINS, rng)}
        for name, start in starts.items():
            for sweeps in SWEEPS:
                states = sweep(likelihood, start.copy(), sweeps, rng)
                found.setdefault((name, sweeps), []).append(np.concatenate([
                    np.abs(states.mean(axis=0) - centre) / spread,
                    states.std(axis=0) / spread]))
    return {key: np.array(rows) for key, rows in found.items()}


def table(datasets: int) -> list[str]:
    """The markdown table of both dimensions."""
    default = SliceSamplingLearner().burn_in
    lines = ["| d | start | sweeps | mean bias / sd: median, worst | sd ratio: median, lowest |",
             "|---|---|---|---|---|"]
    for dim in (4, 5):
        for (start, sweeps), rows in discrepancies(dim, datasets).items():
            half = rows.shape[1] // 2
            bias, ratio = rows[:, :half], rows[:, half:]
            mark = " (the default)" if start == "MAP" and sweeps == default else ""
            lines.append(f"| {dim} | {start} | {sweeps}{mark} | {np.median(bias):.2f}, "
                         f"{bias.max():.2f} | {np.median(ratio):.2f}, {ratio.min():.2f} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--datasets", type=int, default=20)
    parser.add_argument("--output", type=Path)
    args = parser.parse_args()
    start = time.perf_counter()
    lines = table(args.datasets)
    lines += ["", f"{args.datasets} data sets a dimension, {time.perf_counter() - start:.0f} s; "
              f"{machine_description()}; source {source_revision()}."]
    text = "\n".join(lines)
    print(text)
    if args.output is not None:
        args.output.write_text(text + "\n")


if __name__ == "__main__":
    main()
