"""Tables and plots of the benchmark, written as one markdown page.

Pure functions compute each table's rows (:func:`optimizer_rows`, :func:`target_rows`); the
``render_*`` functions turn them into markdown and PNG files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from grasp_peers.dense import DenseResult
from grasp_peers.runner import RunResult
from grasp_peers.stats import Interval, curve_band, difference_interval, mean_interval
from grasp_peers.throughput import Throughput
from peers import OPTIMIZERS

#: The y_gr level the paper reports its time-to-success for.
SUCCESS_LEVEL = 0.5
#: Targets of the benchmark.
DENSE_FRACTION_TARGET = 0.90
WALL_TARGET_SECONDS = 10.0
LEADING = "bo-mcmc"


@dataclass
class ObjectResult:
    """Everything measured on one object."""

    object: str
    label: str
    build_seconds: float
    dense: DenseResult
    repeats: list[tuple[float, ...]]
    runs: dict[str, list[RunResult]] = field(default_factory=dict)


@dataclass
class BenchResults:
    """The whole benchmark."""

    machine: str
    versions: dict[str, str]
    settings: dict[str, Any]
    objects: list[ObjectResult]
    skipped: dict[str, list[str]]
    throughput: list[Throughput]
    profile: tuple[RunResult, str] | None
    seconds: float


def _fmt(value: float | np.floating[Any] | None, digits: int = 3) -> str:
    return "—" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def _interval(interval: Interval, digits: int = 3) -> str:
    return (f"{interval.mean:.{digits}f} [{interval.low:.{digits}f}, "
            f"{interval.high:.{digits}f}]")


def fractions(runs: list[RunResult], dense_best: float) -> np.ndarray:
    """Each run's final best as a fraction of the dense search's best."""
    return np.array([run.final_best / dense_best for run in runs])


def optimizer_rows(result: ObjectResult) -> list[dict[str, str]]:
    """One table row per optimizer of ``result``'s object."""
    rows = []
    dense_best = result.dense.best_y
    for key, runs in result.runs.items():
        finals = [run.final_best for run in runs]
        hits = [run.first_above(SUCCESS_LEVEL) for run in runs]
        reached = [h for h in hits if h is not None]
        seconds = [run.seconds_until(h) for run, h in zip(runs, hits, strict=True)
                   if h is not None]
        n_trials = len(runs[0].y)
        rows.append({
            "optimizer": OPTIMIZERS[key].label,
            "final best y_gr, mean [95 % CI]": _interval(mean_interval(finals)),
            "% of dense best": f"{100 * fractions(runs, dense_best).mean():.1f}",
            f"runs > {SUCCESS_LEVEL}": f"{len(reached)}/{len(runs)}",
            "trials to > 0.5 (median)": _fmt(np.median(reached) if reached else None, 0),
            "s to > 0.5 (median)": _fmt(np.median(seconds) if seconds else None, 1),
            "simulation s/run": _fmt(np.mean([sum(r.simulation) for r in runs]), 2),
            "optimizer s/run": _fmt(np.mean([sum(r.optimizer_seconds) for r in runs]), 2),
            "wall s/run (median)": _fmt(np.median([r.wall for r in runs]), 2),
            f"ask ms at n = {n_trials}": _fmt(1e3 * np.median([r.ask_at_end for r in runs]), 1),
        })
    return rows


def _all_runs(results: BenchResults, key: str) -> list[tuple[ObjectResult, RunResult]]:
    return [(obj, run) for obj in results.objects for run in obj.runs.get(key, [])]


def target_rows(results: BenchResults) -> list[dict[str, str]]:
    """The benchmark's targets, what was measured and whether each was met."""
    rows = []

    def add(target: str, measured: str, met: bool | None) -> None:
        verdict = "n/a" if met is None else ("met" if met else "**missed**")
        rows.append({"target": target, "measured": measured, "verdict": verdict})

    lead = OPTIMIZERS[LEADING].label
    if not _all_runs(results, LEADING):
        add(f"{lead} was run", "not run", None)
        return rows
    share = np.concatenate([fractions(o.runs[LEADING], o.dense.best_y) for o in results.objects])
    interval = mean_interval(share)
    add(f"{lead} final best >= {DENSE_FRACTION_TARGET:.0%} of the dense best, on average",
        f"{100 * interval.mean:.1f} % [{100 * interval.low:.1f}, {100 * interval.high:.1f}]"
        " (mean over objects and seeds, 95 % CI)",
        interval.mean >= DENSE_FRACTION_TARGET)
    for obj in results.objects:
        ours = mean_interval([r.final_best for r in obj.runs[LEADING]])
        for rival in ("random", "sobol"):
            if rival not in obj.runs:
                continue
            theirs = mean_interval([r.final_best for r in obj.runs[rival]])
            add(f"{obj.label}: beats {OPTIMIZERS[rival].label} with non-overlapping 95 % CIs",
                f"{_interval(ours)} vs {_interval(theirs)}",
                ours.low > theirs.high)
        for rival in ("botorch", "tpe"):
            if rival not in obj.runs:
                add(f"{obj.label}: matches or beats {OPTIMIZERS[rival].label}",
                    "not run (compare extra missing)", None)
                continue
            diff = difference_interval([r.final_best for r in obj.runs[LEADING]],
                                       [r.final_best for r in obj.runs[rival]])
            leader = lead if diff.mean >= 0 else OPTIMIZERS[rival].label
            add(f"{obj.label}: matches or beats {OPTIMIZERS[rival].label} on the final best",
                f"difference {_interval(diff)} (Welch 95 % CI; matching = CI contains 0; "
                f"higher mean: {leader})",
                diff.high >= 0.0)
    if _all_runs(results, "botorch"):
        ours = np.mean([np.mean(r.optimizer_seconds) for _, r in _all_runs(results, LEADING)])
        theirs = np.mean([np.mean(r.optimizer_seconds) for _, r in _all_runs(results, "botorch")])
        add(f"{lead} optimizer time per trial below BoTorch's",
            f"{1e3 * ours:.0f} ms vs {1e3 * theirs:.0f} ms (mean over all trials)",
            ours < theirs)
    walls = np.array([r.wall for _, r in _all_runs(results, LEADING)])
    mode = results.settings["mode"]
    add(f"one {len(_all_runs(results, LEADING)[0][1].y)}-trial {mode}-mode run of {lead} "
        f"under {WALL_TARGET_SECONDS:.0f} s wall",
        f"median {np.median(walls):.1f} s, max {walls.max():.1f} s (executor built once per "
        "object beforehand)",
        bool(np.median(walls) < WALL_TARGET_SECONDS))
    return rows


def markdown_table(rows: list[dict[str, str]]) -> str:
    """A markdown table of ``rows`` (all with the same keys)."""
    if not rows:
        return "(no rows)\n"
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(row[k] for k in keys) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def render_curves(result: ObjectResult, path: Path) -> None:
    """Mean best-so-far y_gr with its 95 % band per optimizer, and the dense best."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5), dpi=110)
    for key, runs in result.runs.items():
        curves = np.array([run.best_so_far for run in runs])
        mean, low, high = curve_band(curves)
        trials = np.arange(1, curves.shape[1] + 1)
        (line,) = ax.plot(trials, mean, label=OPTIMIZERS[key].label,
                          linewidth=2.2 if key.startswith("bo") else 1.4)
        ax.fill_between(trials, low, high, color=line.get_color(), alpha=0.15, linewidth=0)
    ax.axhline(result.dense.best_y, color="black", linestyle="--", linewidth=1,
               label=f"dense search best ({result.dense.y.size} Sobol points)")
    ax.axvline(20.5, color="grey", linestyle=":", linewidth=1)
    top = max([result.dense.best_y] + [max(run.final_best for run in runs)
                                        for runs in result.runs.values()])
    ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)
    ax.set_xlabel("trial")
    ax.set_ylabel("best y_gr so far")
    ax.set_title(f"{result.label}: mean best-so-far, 95 % CI bands")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def render_time_split(results: BenchResults, path: Path) -> None:
    """Mean simulation and optimizer seconds per run, per optimizer (all objects)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = [k for k in OPTIMIZERS if _all_runs(results, k)]
    simulation = [np.mean([sum(r.simulation) for _, r in _all_runs(results, k)]) for k in keys]
    optimizer = [np.mean([sum(r.optimizer_seconds) for _, r in _all_runs(results, k)])
                 for k in keys]
    labels = [OPTIMIZERS[k].label for k in keys]
    fig, ax = plt.subplots(figsize=(7.5, 3.8), dpi=110)
    positions = np.arange(len(keys))
    ax.barh(positions, simulation, label="simulation (execute + score)")
    ax.barh(positions, optimizer, left=simulation, label="optimizer (ask + tell)")
    ax.set_yticks(positions, labels)
    ax.invert_yaxis()
    ax.axvline(WALL_TARGET_SECONDS, color="black", linestyle="--", linewidth=1,
               label=f"{WALL_TARGET_SECONDS:.0f} s target")
    n_trials = int(results.settings["n_init"]) + int(results.settings["iterations"])
    ax.set_xlabel(f"seconds per {n_trials}-trial run (mean over objects and seeds)")
    ax.legend(fontsize=8)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
