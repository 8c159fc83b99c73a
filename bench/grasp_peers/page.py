"""The markdown page of the benchmark (docs/bench_ungated.md) and its images."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np

from grasp_peers.report import (
    LEADING,
    BenchResults,
    markdown_table,
    optimizer_rows,
    render_curves,
    render_time_split,
    target_rows,
)
from peers import OPTIMIZERS


def _setup(results: BenchResults) -> str:
    s = results.settings
    objects = ", ".join(o.label for o in results.objects)
    skipped = "".join(
        f"\n- **Skipped**: {OPTIMIZERS[k].label}: module(s) {', '.join(m)} not installed "
        "(`pip install graspbo[compare]`)." for k, m in results.skipped.items())
    return f"""## Setup

- Problem: {objects}; the YCB meshes from `{s['ycb_dir']}` were used. Mode `{s['mode']}`
  (the hand on the 7-DoF arm over the workbench when `arm`), objective y_gr (Eq. 6) with
  w2 = 1 (Q_eps), ideal contact sensing, the 4-D pose space (palm x, y, z in the enlarged
  bounding box, roll). One executor per object is built once and every optimizer and seed
  evaluates on that same instance.
- Budget: {s['n_init']} + {s['iterations']} trials, seeds {s['seeds']}. graspbo BO: scrambled
  Sobol design of {s['n_init']}, then the GP with MCMC (slice-sampled) or ML-II
  hyperparameters and log-EI. BoTorch: {s['n_init']} scrambled Sobol points, then
  `SingleTaskGP` (default priors, standardized y, ML-II fit) + `LogExpectedImprovement`
  maximized by `optimize_acqf` (10 restarts, 512 raw samples). TPE: Optuna's `TPESampler`
  (multivariate) after {s['n_init']} random start-up trials. CMA-ES: `cma` from the cube's
  centre, sigma0 = 0.25, default population, bound transform to [0, 1]. Random and Sobol
  search: {s['n_init'] + s['iterations']} independent uniform / scrambled Sobol points.
  Every optimizer works on the unit cube, mapped affinely onto the pose space.
- Timing: *simulation* = executing and scoring one pose; *optimizer* = ask + tell; *wall* =
  the whole run. Runs are sequential in one process (one thread for BLAS and torch).
- 95 % CIs are Student-t intervals of the mean over the seeds.{skipped}
"""


def _object_section(obj, images: Path, doc_dir: Path) -> str:
    image = images / f"bench_best_so_far_{obj.object}.png"
    render_curves(obj, image)
    cached = sum(run.cached for runs in obj.runs.values() for run in runs)
    note = (f"\n{cached} of the runs above were reused from the run cache of an earlier "
            "invocation with the same code and problem.\n" if cached else "")
    return (f"### {obj.label}\n\n{markdown_table(optimizer_rows(obj))}{note}\n"
            f"![best so far, {obj.label}]({image.relative_to(doc_dir).as_posix()})\n")


def _dense_section(results: BenchResults) -> str:
    rows = []
    for obj in results.objects:
        seen = [(run.final_best, OPTIMIZERS[key].label, run.seed)
                for key, runs in obj.runs.items() for run in runs]
        best_run = max(seen) if seen else (float("nan"), "—", -1)
        pose = obj.dense.x[int(np.argmax(obj.dense.y))]
        rows.append({
            "object": obj.label,
            "points": str(obj.dense.y.size),
            "best y_gr (the limit)": f"{obj.dense.best_y:.4f}",
            "at x, y, z (m), roll (rad)": ", ".join(f"{v:.3f}" for v in pose),
            "points with y > 0": f"{np.mean(obj.dense.y > 0):.1%}",
            "feasible": f"{obj.dense.feasible.mean():.1%}",
            "best of any optimizer run": f"{best_run[0]:.4f} ({best_run[1]}, seed {best_run[2]})",
            "reused from store": str(obj.dense.reused),
        })
    return ("## The limit: dense Sobol search\n\nThe best y_gr of a scrambled Sobol search of "
            "the whole pose space is the reference each optimizer's final best is divided by "
            "(\"% of dense best\"). It is stored in the run store and reused by later runs. "
            "It is a lower bound of the true maximum: an optimizer can exceed 100 %.\n\n"
            + markdown_table(rows))


def _determinism_section(results: BenchResults) -> str:
    rows = []
    for obj in results.objects:
        for stored, *again in obj.repeats:
            rows.append({"object": obj.label, "stored y": f"{stored:.6f}",
                         "repeat 1": f"{again[0]:.6f}", "repeat 2": f"{again[1]:.6f}",
                         "max abs difference": f"{max(abs(a - stored) for a in again):.2e}"})
    diffs = [abs(a - s) for o in results.objects for s, *rest in o.repeats for a in rest]
    verdict = ("Every repeat reproduced its stored value exactly." if max(diffs, default=0) == 0
               else "**Some repeats differ from their stored value**: an evaluation of the same "
               "pose is not exactly reproducible on the shared executor, so optimizers see a "
               f"small noise (largest difference {max(diffs):.2e}). Bullet's "
               "saveState/restoreState, which resets the world between evaluations, is known "
               "not to be deterministic with compound (V-HACD) collision shapes "
               "(bulletphysics/bullet3 issue 4387).")
    return ("## Determinism: the same pose, evaluated again\n\nThe five best dense points of "
            "each object, re-evaluated twice on the same executor after everything else.\n\n"
            + markdown_table(rows) + "\n" + verdict + "\n")


def _throughput_section(results: BenchResults, images: Path, doc_dir: Path) -> str:
    rows = [{"case": t.label, "points": str(t.seconds.size),
             "evaluations/s": f"{t.per_second:.1f}", "median ms": f"{t.median_ms():.1f}",
             "median ms, feasible": f"{t.median_ms(True):.1f}",
             "median ms, infeasible": f"{t.median_ms(False):.1f}",
             "feasible share": f"{t.feasible_share:.1%}"} for t in results.throughput]
    builds = "; ".join(f"{o.label} {o.build_seconds:.2f} s" for o in results.objects)
    overhead = []
    for key in OPTIMIZERS:
        runs = [r for o in results.objects for r in o.runs.get(key, [])]
        if not runs:
            continue
        n = len(runs[0].y)
        overhead.append({
            "optimizer": OPTIMIZERS[key].label,
            f"ask ms at n = {n} (median)": f"{1e3 * np.median([r.ask_at_end for r in runs]):.1f}",
            "optimizer ms/trial, last 10 trials (median)":
                f"{1e3 * np.median([np.mean(r.optimizer_seconds[-10:]) for r in runs]):.1f}",
            "simulation ms/trial over its runs (median)":
                f"{1e3 * np.median([np.median(r.simulation) for r in runs]):.1f}",
            "share of run time in the optimizer":
                f"{np.mean([sum(r.optimizer_seconds) / r.wall for r in runs]):.0%}",
        })
    image = images / "bench_time_split.png"
    render_time_split(results, image)
    return ("## Throughput and where the time goes\n\nGrasp evaluations of scrambled Sobol "
            "points of the whole pose space (the arm-mode rows are the dense search). An "
            "infeasible pose (unreachable, in collision with the workbench) ends before any "
            "physics, so the rate depends on the share of feasible poses.\n\n"
            + markdown_table(rows)
            + f"\nExecutor build (world, object settling, arm capability map): {builds}.\n\n"
            "Optimizer overhead per trial:\n\n" + markdown_table(overhead)
            + f"\n![time split]({image.relative_to(doc_dir).as_posix()})\n")


def _profile_section(results: BenchResults) -> str:
    if results.profile is None:
        return ""
    run, text = results.profile
    return (f"## Profile of one run\n\n{OPTIMIZERS[run.optimizer].label}, {run.object}, seed "
            f"{run.seed}, under cProfile (which slows Python code down): wall {run.wall:.1f} s, "
            f"simulation {sum(run.simulation):.1f} s, optimizer "
            f"{sum(run.optimizer_seconds):.1f} s. Top functions by cumulative time:\n\n"
            f"```text\n{text}\n```\n")


def _notes(results: BenchResults, rows: list[dict[str, str]]) -> str:
    missed = [row for row in rows if row["verdict"] == "**missed**"]
    head = ("## Closing note\n\nNo measured target was missed in this run.\n" if not missed else
            "## Closing note: targets missed\n\n"
            + "\n".join(f"- {row['target']}: {row['measured']}." for row in missed) + "\n")
    facts = []
    for obj in results.objects:
        near = float(np.mean(obj.dense.y >= 0.9 * obj.dense.best_y))
        hit = 1.0 - (1.0 - near) ** int(results.settings["n_init"] + results.settings["iterations"])
        facts.append(f"- {obj.label}: {near:.2%} of the dense points reach 90 % of its best "
                     f"(a uniform search of the same budget lands there with probability "
                     f"{hit:.0%}); {np.mean(obj.dense.y > 0):.1%} of them score above 0.")
    n_init = int(results.settings["n_init"])
    for key in ("bo-mcmc", "bo-ml2", "botorch"):
        runs = [r for o in results.objects for r in o.runs.get(key, [])]
        flat = [r for r in runs if max(r.y[:n_init]) <= 0.0]
        if not runs or not flat:
            continue
        rest = [r for r in runs if max(r.y[:n_init]) > 0.0]
        rest_text = (f", the other {len(rest)} at {np.mean([r.final_best for r in rest]):.3f}"
                     if rest else "")
        edge = np.mean([np.mean(np.any((np.array(r.u[n_init:]) < 1e-3)
                                       | (np.array(r.u[n_init:]) > 1 - 1e-3), axis=1))
                        for r in flat if len(r.u) > n_init]) if flat[0].u else float("nan")
        facts.append(
            f"- {OPTIMIZERS[key].label}: {len(flat)} of {len(runs)} runs saw only y = 0 in "
            f"their {n_init} initial trials; they ended at a mean best of "
            f"{np.mean([r.final_best for r in flat]):.3f} ({sum(r.final_best <= 0 for r in flat)}"
            f" still at 0){rest_text}; {edge:.0%} of the later trials of those runs lay on the "
            "cube's boundary (with a constant y a GP's mean is flat and its acquisition "
            "follows the posterior variance, largest at the corners).")
    behaviour = []
    for key in OPTIMIZERS:
        runs = [r for o in results.objects for r in o.runs.get(key, [])]
        if not runs:
            continue
        tails = [np.array(r.y[n_init:]) for r in runs]
        repeated = np.mean([np.mean([y > 0 and y in set(r.y[:n_init + i])
                                     for i, y in enumerate(tail)])
                            for r, tail in zip(runs, tails, strict=True) if tail.size])
        zero = np.mean([np.mean(tail <= 0.0) for tail in tails if tail.size])
        boundary = [np.mean(np.any((np.array(r.u[n_init:]) < 1e-3)
                                   | (np.array(r.u[n_init:]) > 1 - 1e-3), axis=1))
                    for r in runs if len(r.u) > n_init]
        behaviour.append({"optimizer": OPTIMIZERS[key].label,
                          "y = 0": f"{zero:.0%}",
                          "y > 0 and equal to an earlier y of the run": f"{repeated:.0%}",
                          "on the cube's boundary": f"{np.mean(boundary):.0%}" if boundary
                          else "—"})
    lead = [r for o in results.objects for r in o.runs.get(LEADING, [])]
    if lead:
        sim = np.median([sum(r.simulation) for r in lead])
        opt = np.median([sum(r.optimizer_seconds) for r in lead])
        late = np.median([np.mean(r.optimizer_seconds[-10:]) for r in lead])
        facts.append(f"- {OPTIMIZERS[LEADING].label} time per run (medians): simulation "
                     f"{sim:.1f} s, optimizer {opt:.1f} s; an ask costs {1e3 * late:.0f} ms over "
                     "the last ten trials (hyperparameter sampling and acquisition search, "
                     "see the profile).")
    table = ("\nWhat the trials after the first " + str(n_init) + " were (means over runs): "
             "y_gr is piecewise constant wherever Q_m = 0 (AR and CR count links and contacts), "
             "so a value met again marks a plateau.\n\n" + markdown_table(behaviour)
             if behaviour else "")
    return (head + "\nWhat the measurements say about the problem and the time:\n\n"
            + "\n".join(facts) + "\n" + table)


def write_page(results: BenchResults, output: Path, images: Path) -> None:
    """Write the benchmark page ``output`` and its images into ``images``."""
    output.parent.mkdir(parents=True, exist_ok=True)
    images.mkdir(parents=True, exist_ok=True)
    doc_dir = output.parent
    targets = target_rows(results)
    versions = ", ".join(f"{k} {v}" for k, v in results.versions.items())
    stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = [
        "# Un-gated benchmark: graspbo against its peers and against the limit\n",
        "Every optimizer spends a trial on an infeasible pose here; the gated benchmark on five "
        "objects is [benchmarks.md](benchmarks.md).\n",
        f"Generated by `PYTHONPATH=bench {results.settings['command']}` on {stamp} in "
        f"{results.seconds / 60:.1f} min.\n",
        f"- Machine: {results.machine}\n- Versions: {versions}\n",
        _setup(results),
        "## Targets\n\nLeading optimizer: " + OPTIMIZERS[LEADING].label + ".\n\n"
        + markdown_table(targets),
        "## Results per object\n",
        *(_object_section(obj, images, doc_dir) for obj in results.objects),
        _dense_section(results),
        _throughput_section(results, images, doc_dir),
        _determinism_section(results),
        _profile_section(results),
        _notes(results, targets),
    ]
    output.write_text("\n".join(parts))
