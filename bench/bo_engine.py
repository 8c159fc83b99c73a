"""Benchmark of the BO engine: time per ask against n, and best value after 70 evaluations.

Prints a markdown table (and writes it with ``--output``):

* median wall time of one ``ask()`` (hyperparameter relearn + acquisition maximization) with
  n = 20, 70, 200 observations of the 4-D Hartmann function, for MCMC and ML-II
  hyperparameters, and BoTorch's SingleTaskGP + LogEI iteration when it is installed;
* the latency of one step of a user's loop (tell the last point, ask the next) at n = 20, 45,
  70 observations in d = 4 and d = 5, p50 and p95 over repeats, for this engine (MCMC, its
  defaults), BoTorch (SingleTaskGP + LogEI) and Optuna's GPSampler, each through its peer
  wrapper in ``bench/peers`` (see :func:`step_latencies`);
* best value after 20 Sobol + 50 model-based evaluations, mean and 95 % t-interval over the
  seeds, on Branin, Hartmann-6 and Hartmann-4, for this engine, random search, Sobol search and
  BoTorch (``pip install graspbo[compare]``).

Run: ``python bench/bo_engine.py [--seeds 10] [--output docs/bench_bo_engine.md]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import TypeVar

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy import stats  # noqa: E402

from grasp_peers.machine import machine_description, source_revision, versions  # noqa: E402
from graspbo.bo import (  # noqa: E402
    AskTellOptimizer,
    BayesianOptimizer,
    RandomSearch,
    SobolSearch,
)
from graspbo.bo.design import sobol_points  # noqa: E402
from graspbo.bo.testfunctions import (  # noqa: E402
    BRANIN,
    HARTMANN4,
    HARTMANN6,
    TestFunction,
    hartmann,
)
from peers import OPTIMIZERS, GraspboOptimizer, UnitCubeOptimizer  # noqa: E402
from peers.optuna_study import StudyOptimizer  # noqa: E402

T = TypeVar("T")

N_INIT, N_BO = 20, 50
FUNCTIONS = (BRANIN, HARTMANN6, HARTMANN4)


def botorch_available() -> bool:
    """Whether the ``compare`` extra (torch + botorch) is importable."""
    try:
        import botorch  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        return False
    return True


# -- this engine and the baselines --------------------------------------------------------------
def run_ours(f: TestFunction, seed: int, kind: str) -> tuple[float, list[float]]:
    """Best value after N_INIT + N_BO evaluations and the wall time of each model-based ask."""
    opt: AskTellOptimizer
    if kind == "bo":
        opt = BayesianOptimizer(f.space, n_init=N_INIT, seed=seed, direction="minimize")
    elif kind == "random":
        opt = RandomSearch(f.space, seed=seed, direction="minimize")
    else:
        opt = SobolSearch(f.space, seed=seed, direction="minimize")
    times = []
    for i in range(N_INIT + N_BO):
        start = time.perf_counter()
        x = opt.ask()
        if i >= N_INIT:
            times.append(time.perf_counter() - start)
        opt.tell(x, f(x))
    return opt.best[1], times


#: The phases of an ask (:attr:`BayesianOptimizer.ask_timings`), in the order of the table.
PHASES = ("hyperparameters", "surrogate", "global", "local")


def ask_time(hyperparameters: str, n: int, repeats: int) -> tuple[float, dict[str, float]]:
    """Median seconds of one ask with ``n`` Hartmann-4 observations (chains already warm), and
    the median seconds of each of its phases."""
    f = HARTMANN4
    u = sobol_points(4, n + repeats, np.random.default_rng(123))
    x = f.space.from_unit(u)
    y = np.array([f(p) for p in x])
    opt = BayesianOptimizer(f.space, n_init=min(N_INIT, n), seed=0, direction="minimize",
                            hyperparameters=hyperparameters)
    opt.tell(x[: n - 1], y[: n - 1])
    opt.ask()  # a cold start (MAP + burn-in) happens once per run; not what is timed
    times = []
    phases: dict[str, list[float]] = {name: [] for name in (*PHASES, "rest")}
    for i in range(n - 1, n - 1 + repeats):
        opt.tell(x[i], y[i])
        start = time.perf_counter()
        opt.ask()
        times.append(time.perf_counter() - start)
        split = opt.ask_timings
        for name in PHASES:
            phases[name].append(split.get(name, 0.0))
        phases["rest"].append(times[-1] - sum(split.values()))
    return float(np.median(times)), {name: float(np.median(v)) for name, v in phases.items()}


# -- one step of a user's loop: tell + ask --------------------------------------------------------
#: The optimizers whose step latency is compared (keys of ``peers.OPTIMIZERS``), and their labels.
LATENCY_PEERS = {"bo-mcmc": "graspbo (MCMC)", "botorch": "BoTorch STGP + LogEI",
                 "optuna-gp": "Optuna GPSampler"}
#: The observation counts and dimensions of the latency table.
LATENCY_SIZES = (20, 45, 70)
LATENCY_DIMS = (4, 5)


@dataclass
class StepLatency:
    """The timed steps of one optimizer at one ``(d, n)``: seconds of each tell + ask, and for
    graspbo the seconds of its tell and of each phase of its ask."""

    total: list[float] = field(default_factory=list)
    phases: dict[str, list[float]] = field(default_factory=dict)

    def add_phase(self, name: str, seconds: float) -> None:
        """Record ``seconds`` for the phase ``name`` of the last step."""
        self.phases.setdefault(name, []).append(seconds)


def prefill(optimizer: UnitCubeOptimizer, u: np.ndarray, y: np.ndarray) -> None:
    """Give ``optimizer`` the observations ``u`` ``(n, d)``, ``y`` ``(n,)`` without asks: an
    Optuna study gets them as completed trials, the others are told them one by one."""
    if isinstance(optimizer, StudyOptimizer):
        optimizer.add_observations(u, y)
        return
    for point, value in zip(u, y, strict=True):
        optimizer.tell(point, float(value))


def timed_step(key: str, dim: int, n: int, repeat: int, record: StepLatency) -> None:
    """One user's step of the optimizer ``key`` at ``n`` observations, added to ``record``.

    The optimizer (seed ``repeat``, initial design 20) is given the first ``n - 1`` points of a
    scrambled Sobol sequence (seeded by ``repeat``) with their values of the maximized
    ``-hartmann`` on ``[0, 1]^dim``, then asked once untimed, as the loop's previous step would
    (graspbo's chains and Optuna's kernel cache are warm from it; at n = 20 it is a design or
    start-up point, so the timed ask is the run's first model ask, cold, as in a real run).
    What is timed is the tell of that point's value and the ask after it, n observations.
    """
    u = sobol_points(dim, n - 1, np.random.default_rng(10_000 + repeat))
    y = np.array([-hartmann(p) for p in u])
    optimizer = OPTIMIZERS[key].make(dim, seed=repeat, n_init=N_INIT)
    prefill(optimizer, u, y)
    point = optimizer.ask()
    value = -hartmann(point)
    start = time.perf_counter()
    optimizer.tell(point, value)
    told = time.perf_counter()
    optimizer.ask()
    end = time.perf_counter()
    record.total.append(end - start)
    if isinstance(optimizer, GraspboOptimizer) and isinstance(optimizer.inner,
                                                               BayesianOptimizer):
        split = optimizer.inner.ask_timings
        record.add_phase("tell", told - start)
        for name in PHASES:
            record.add_phase(name, split.get(name, 0.0))
        record.add_phase("rest", end - told - sum(split.values()))


def step_latencies(keys: list[str], repeats: int) -> dict[tuple[str, int, int], StepLatency]:
    """Every optimizer's timed steps at every ``(d, n)``, by ``(key, d, n)``.

    The optimizers take turns within each repeat, so a change in the machine's load falls on
    all of them alike. One untimed step of each first loads its libraries.
    """
    if "torch" in {name for key in keys for name in OPTIMIZERS[key].requires}:
        import torch

        torch.set_num_threads(1)
    for key in keys:
        timed_step(key, LATENCY_DIMS[0], LATENCY_SIZES[0], repeats, StepLatency())
    records = {(key, d, n): StepLatency() for key in keys for d in LATENCY_DIMS
               for n in LATENCY_SIZES}
    for d in LATENCY_DIMS:
        for n in LATENCY_SIZES:
            start = time.perf_counter()
            for repeat in range(repeats):
                for key in keys:
                    timed_step(key, d, n, repeat, records[(key, d, n)])
            print(f"  [latency d={d} n={n}: {time.perf_counter() - start:.1f} s]", flush=True)
    return records


def percentiles_ms(values: list[float]) -> tuple[float, float]:
    """p50 and p95 of ``values`` (seconds) in milliseconds."""
    p50, p95 = np.percentile(values, [50, 95])
    return 1000 * float(p50), 1000 * float(p95)


def latency_tables(keys: list[str], repeats: int,
                   records: dict[tuple[str, int, int], StepLatency]) -> list[str]:
    """Markdown lines of the step-latency table and of graspbo's phase split."""
    peers = [k for k in keys if k != "bo-mcmc"]
    lines = ["", f"Latency of one step of a user's loop (tell the last value + ask the next "
             f"point), milliseconds, p50 / p95 over {repeats} repeats (each a fresh optimizer "
             "seeded by the repeat, told the first n - 1 points of a scrambled Sobol sequence "
             "and asked once untimed; see `timed_step`). Objective: -Hartmann on [0, 1]^d, "
             "d = 4 (Hartmann-4) and d = 5 (the first five coordinates of Hartmann-6), "
             "standing for the pose and pose + stiffness spaces. Target: graspbo's p95 below "
             "every GP peer's p50.", ""]
    header = "| d | n | " + " | ".join(f"{LATENCY_PEERS[k]} p50 / p95" for k in keys) + " |"
    rule = "|---|---|" + "---|" * len(keys)
    if peers:
        header += " lowest peer p50 / graspbo p95 | target met |"
        rule += "---|---|"
    lines += [header, rule]
    for d in LATENCY_DIMS:
        for n in LATENCY_SIZES:
            cells = []
            for key in keys:
                p50, p95 = percentiles_ms(records[(key, d, n)].total)
                cells.append(f"{p50:.0f} / {p95:.0f}")
            row = f"| {d} | {n} | " + " | ".join(cells) + " |"
            if peers:
                ours = percentiles_ms(records[("bo-mcmc", d, n)].total)[1]
                lowest = min(percentiles_ms(records[(k, d, n)].total)[0] for k in peers)
                row += f" {lowest / ours:.2f}x | {'yes' if ours < lowest else 'no'} |"
            lines.append(row)
    if "bo-mcmc" not in keys:
        return lines
    names = ("tell", *PHASES, "rest")
    lines += ["", "Where graspbo's step goes: p50 / p95 milliseconds of its tell and of each "
              "phase of its ask (`BayesianOptimizer.ask_timings`; rest: bookkeeping) over the "
              "same steps (each column's percentiles on its own).", "",
              "| d | n | step | " + " | ".join(names) + " |",
              "|---|---|---|" + "---|" * len(names)]
    for d in LATENCY_DIMS:
        for n in LATENCY_SIZES:
            record = records[("bo-mcmc", d, n)]
            split = [percentiles_ms(record.phases[name]) for name in names]
            total = percentiles_ms(record.total)
            lines.append(f"| {d} | {n} | {total[0]:.0f} / {total[1]:.0f} | "
                         + " | ".join(f"{a:.1f} / {b:.1f}" for a, b in split) + " |")
    return lines


# -- BoTorch ------------------------------------------------------------------------------------
def _botorch_step(train_x, train_y, dim: int):
    import torch
    from botorch.acquisition import LogExpectedImprovement
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.optim import optimize_acqf
    from gpytorch.mlls import ExactMarginalLogLikelihood

    model = SingleTaskGP(train_x, train_y)
    fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model))
    acq = LogExpectedImprovement(model, best_f=train_y.max())
    bounds = torch.stack([torch.zeros(dim, dtype=torch.double),
                          torch.ones(dim, dtype=torch.double)])
    candidate, _ = optimize_acqf(acq, bounds=bounds, q=1, num_restarts=10, raw_samples=512)
    return candidate.detach()[0]


def run_botorch(f: TestFunction, seed: int) -> tuple[float, list[float]]:
    """BoTorch loop: 20 scrambled Sobol, 50 steps of SingleTaskGP + LogEI, maximizing -f."""
    import torch

    torch.set_num_threads(1)
    torch.manual_seed(seed)
    dim = f.space.dim
    u = torch.quasirandom.SobolEngine(dim, scramble=True, seed=seed).draw(N_INIT).double()
    ys = [-f(f.space.from_unit(p.numpy())) for p in u]
    train_x, train_y = u, torch.tensor(ys, dtype=torch.double).unsqueeze(-1)
    times = []
    for _ in range(N_BO):
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cand = _botorch_step(train_x, train_y, dim)
        times.append(time.perf_counter() - start)
        y = -f(f.space.from_unit(cand.numpy()))
        train_x = torch.cat([train_x, cand[None, :]])
        train_y = torch.cat([train_y, torch.tensor([[y]], dtype=torch.double)])
    return -float(train_y.max()), times


def botorch_step_time(n: int, repeats: int) -> float:
    """Median seconds of one BoTorch iteration (fit + optimize_acqf) at ``n`` points, d = 4."""
    import torch

    torch.set_num_threads(1)
    f = HARTMANN4
    u = sobol_points(4, n, np.random.default_rng(123))
    train_x = torch.tensor(u, dtype=torch.double)
    train_y = torch.tensor([[-f(f.space.from_unit(p))] for p in u], dtype=torch.double)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _botorch_step(train_x, train_y, 4)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


# -- report -------------------------------------------------------------------------------------
def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % t-interval."""
    arr = np.asarray(values)
    if arr.size < 2:
        return float(arr.mean()), float("nan")
    half = stats.t.ppf(0.975, arr.size - 1) * arr.std(ddof=1) / np.sqrt(arr.size)
    return float(arr.mean()), float(half)


def machine() -> str:
    """One line describing the machine and library versions."""
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    parts = [platform.machine(), f"{os.cpu_count()} CPUs", f"load {load:.1f}",
             f"Python {platform.python_version()}", f"numpy {np.__version__}",
             f"scipy {scipy.__version__}", "BLAS threads 1"]
    if botorch_available():
        import botorch
        import torch

        parts += [f"torch {torch.__version__}", f"botorch {botorch.__version__}"]
    return ", ".join(parts)


def timed(label: str, fn: Callable[[], T]) -> T:
    start = time.perf_counter()
    out = fn()
    print(f"  [{label}: {time.perf_counter() - start:.1f} s]", flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds per method and function")
    parser.add_argument("--repeats", type=int, default=15, help="asks timed per n")
    parser.add_argument("--latency-repeats", type=int, default=30,
                        help="timed tell + ask steps per optimizer, d and n")
    parser.add_argument("--no-botorch", action="store_true", help="skip BoTorch even if present")
    parser.add_argument("--timing-only", action="store_true", help="skip the 70-evaluation runs")
    parser.add_argument("--output", type=Path, help="also write the tables to this file")
    args = parser.parse_args()
    use_botorch = botorch_available() and not args.no_botorch
    seeds = range(args.seeds)
    load_at_start = os.getloadavg()

    print("timing asks ...", flush=True)
    sizes = (20, 70, 200)
    timing: dict[tuple[str, int], float] = {}
    phase_split: dict[int, dict[str, float]] = {}
    for n in sizes:
        timing[("mcmc", n)], phase_split[n] = timed(
            f"mcmc n={n}", partial(ask_time, "mcmc", n, args.repeats))
        timing[("ml2", n)] = timed(f"ml2 n={n}", partial(ask_time, "ml2", n, args.repeats))[0]
        if use_botorch:
            timing[("botorch", n)] = timed(f"botorch n={n}", partial(botorch_step_time, n, 5))

    print("timing tell + ask steps ...", flush=True)
    latency_keys = [key for key in LATENCY_PEERS if not OPTIMIZERS[key].missing()
                    and not (key == "botorch" and args.no_botorch)]
    latency = step_latencies(latency_keys, args.latency_repeats)

    methods = ["bo", "random", "sobol"] + (["botorch"] if use_botorch else [])
    functions = () if args.timing_only else FUNCTIONS
    results: dict[tuple[str, str], list[float]] = {}
    step_times: dict[tuple[str, str], list[float]] = {}
    for f in functions:
        for method in methods:
            print(f"{f.name} / {method} ...", flush=True)
            best, times = [], []
            start = time.perf_counter()
            for seed in seeds:
                value, t = run_botorch(f, seed) if method == "botorch" else run_ours(
                    f, seed, method)
                best.append(value)
                times.extend(t)
            print(f"  [{time.perf_counter() - start:.0f} s] mean best {np.mean(best):.5f}",
                  flush=True)
            results[(f.name, method)] = best
            step_times[(f.name, method)] = times

    lines = [f"Machine: {machine()}.", ""]
    lines += ["Median wall time of one ask (relearn + acquisition maximization), Hartmann-4 "
              "data, d = 4; BoTorch: one SingleTaskGP + LogEI iteration (fit_gpytorch_mll + "
              "optimize_acqf, 10 restarts, 512 raw samples).", ""]
    header = "| n | this engine, MCMC (10 samples) [s] | this engine, ML-II [s] |"
    rule = "|---|---|---|"
    if use_botorch:
        header += " BoTorch [s] | BoTorch / MCMC |"
        rule += "---|---|"
    lines += [header, rule]
    for n in sizes:
        row = f"| {n} | {timing[('mcmc', n)]:.4f} | {timing[('ml2', n)]:.4f} |"
        if use_botorch:
            ratio = timing[("botorch", n)] / timing[("mcmc", n)]
            row += f" {timing[('botorch', n)]:.4f} | {ratio:.1f}x |"
        lines.append(row)
    lines += ["", "Where an MCMC ask's time goes: median milliseconds of each phase "
              "(`BayesianOptimizer.ask_timings`) over the same asks, and of the rest "
              "(bookkeeping).",
              "", "| n | ask | " + " | ".join(PHASES) + " | rest |",
              "|---|---|" + "---|" * (len(PHASES) + 1)]
    for n in sizes:
        split = phase_split[n]
        cells = " | ".join(f"{1000 * split[name]:.1f}" for name in (*PHASES, "rest"))
        lines.append(f"| {n} | {1000 * timing[('mcmc', n)]:.1f} | {cells} |")
    lines += latency_tables(latency_keys, args.latency_repeats, latency)
    lines += ["", f"Source {source_revision()}; {machine_description(load_at_start)}; one "
              "BLAS / OpenMP / torch thread; " + ", ".join(
                  f"{name} {version}" for name, version in versions().items()
                  if name in ("torch", "botorch", "gpytorch", "optuna")) + "."]
    if functions:
        lines += quality_tables(args.seeds, methods, use_botorch, results, step_times)
    table = "\n".join(lines)
    print()
    print(table)
    if args.output is not None:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text("# BO engine benchmark (`python bench/bo_engine.py`)\n\n"
                               + table + "\n")


def quality_tables(
    n_seeds: int, methods: list[str], use_botorch: bool,
    results: dict[tuple[str, str], list[float]], step_times: dict[tuple[str, str], list[float]],
) -> list[str]:
    """Markdown lines of the best-value and per-iteration-time tables."""
    names = {"bo": "this engine (MCMC, EI)", "random": "random", "sobol": "Sobol",
             "botorch": "BoTorch STGP + LogEI"}
    lines = ["", f"Best value after {N_INIT} + {N_BO} evaluations (minimization), mean ± 95 % "
             f"t-interval half-width over {n_seeds} seeds (0..{n_seeds - 1}).", ""]
    lines.append("| function | optimum | " + " | ".join(names[m] for m in methods) + " |")
    lines.append("|---|---|" + "---|" * len(methods))
    for f in FUNCTIONS:
        cells = []
        for m in methods:
            mean, half = mean_ci(results[(f.name, m)])
            cells.append(f"{mean:.5f} ± {half:.5f}")
        lines.append(f"| {f.name} | {f.minimum:.5f} | " + " | ".join(cells) + " |")
    lines += ["", "Median seconds per model-based iteration inside those runs (n = 20..69).", ""]
    model_methods = ["bo"] + (["botorch"] if use_botorch else [])
    lines.append("| function | " + " | ".join(names[m] for m in model_methods) + " |")
    lines.append("|---|" + "---|" * len(model_methods))
    for f in FUNCTIONS:
        cells = [f"{np.median(step_times[(f.name, m)]):.4f}" for m in model_methods]
        lines.append(f"| {f.name} | " + " | ".join(cells) + " |")
    lines += ["", "Per-seed best (this engine): " + "; ".join(
        f"{f.name}: " + " ".join(f"{v:.4f}" for v in results[(f.name, 'bo')])
        for f in FUNCTIONS)]
    if use_botorch:
        lines += ["Per-seed best (BoTorch): " + "; ".join(
            f"{f.name}: " + " ".join(f"{v:.4f}" for v in results[(f.name, 'botorch')])
            for f in FUNCTIONS)]
    return lines


if __name__ == "__main__":
    main()
