"""Time of one ask with and without input noise (unscented EI), MCMC, Hartmann-4, n = 70.

Each ask relearns the hyperparameters (warm chains: one slice-sampling sweep) and maximizes
the acquisition; the medians over ``--repeats`` asks at n = 70, 71, ... are printed as a
markdown table. Run: ``python bench/unscented_ask.py [--repeats 15]``.
"""

from __future__ import annotations

import argparse
import os
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

from graspbo.bo import BayesianOptimizer  # noqa: E402
from graspbo.bo.design import sobol_points  # noqa: E402
from graspbo.bo.testfunctions import HARTMANN4  # noqa: E402

N = 70


def ask_times(noises: list[tuple[float, ...] | None], repeats: int) -> list[list[float]]:
    """Seconds of each ask at ``n = N, N + 1, ...`` observations (chains already warm), one
    list per input-noise setting; the settings take turns, so machine load hits them alike."""
    f = HARTMANN4
    x = f.space.from_unit(sobol_points(4, N + repeats, np.random.default_rng(123)))
    y = np.array([f(p) for p in x])
    opts = [BayesianOptimizer(f.space, n_init=20, seed=0, direction="minimize",
                              input_noise=noise) for noise in noises]
    for opt in opts:
        opt.tell(x[: N - 1], y[: N - 1])
        opt.ask()  # the cold start (MAP + burn-in) happens once per run; not timed
    times: list[list[float]] = [[] for _ in opts]
    for i in range(N - 1, N - 1 + repeats):
        for opt, spent in zip(opts, times, strict=True):
            opt.tell(x[i], y[i])
            start = time.perf_counter()
            opt.ask()
            spent.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    labels = ["plain EI", "unscented EI, sd 0.05"]
    times = ask_times([None, (0.05,) * 4], args.repeats)
    print("| acquisition | median ask (s) | min | max |\n|---|---|---|---|")
    for label, spent in zip(labels, times, strict=True):
        print(f"| {label} | {np.median(spent):.3f} | {min(spent):.3f} | {max(spent):.3f} |")
    print(f"\nratio of the medians, unscented / plain: "
          f"{np.median(times[1]) / np.median(times[0]):.2f}")


if __name__ == "__main__":
    main()
