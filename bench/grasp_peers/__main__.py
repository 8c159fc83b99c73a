"""Command line of the grasp benchmark: ``PYTHONPATH=bench python -m grasp_peers [options]``.

Runs every optimizer on the same grasp problem per object, the dense search (cached in a run
store), throughput measurements and a profile, then writes the markdown page and its plots.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from grasp_peers.dense import dense_search, repeat_check  # noqa: E402
from grasp_peers.machine import machine_description, versions  # noqa: E402
from grasp_peers.page import write_page  # noqa: E402
from grasp_peers.problems import code_hash, open_problem  # noqa: E402
from grasp_peers.report import BenchResults, ObjectResult  # noqa: E402
from grasp_peers.runner import RunCache, run_optimizer, warm_up  # noqa: E402
from grasp_peers.throughput import profile_run, sobol_throughput  # noqa: E402
from peers import OPTIMIZERS  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
LABELS = {"mustard_bottle": "mustard bottle (YCB)", "ycb_mug": "mug (YCB)"}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(prog="grasp_peers", description=__doc__)
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    parser.add_argument("--objects", default="mustard_bottle,ycb_mug",
                        help="comma-separated catalogue names (default mustard_bottle,ycb_mug)")
    parser.add_argument("--optimizers", default=",".join(OPTIMIZERS),
                        help=f"comma-separated subset of {','.join(OPTIMIZERS)}")
    parser.add_argument("--mode", choices=("arm", "free"), default="arm")
    parser.add_argument("--dense", type=int, default=4096, help="dense Sobol points per object")
    parser.add_argument("--init", type=int, default=20, help="initial trials (default 20)")
    parser.add_argument("--iterations", type=int, default=50, help="trials after the design")
    parser.add_argument("--throughput-points", type=int, default=512,
                        help="free-hand Sobol points timed per object (default 512)")
    parser.add_argument("--ycb-dir", default=os.environ.get("GRASPBO_YCB_DIR",
                                                            "/work/shared/ycb"))
    parser.add_argument("--store", type=Path, default=REPO / "out" / "bench" / "bench.sqlite",
                        help="run store caching the dense search")
    parser.add_argument("--cache", type=Path, default=REPO / "out" / "bench" / "runs",
                        help="directory of cached completed runs")
    parser.add_argument("--no-cache", action="store_true", help="rerun every optimizer run")
    parser.add_argument("--no-profile", action="store_true")
    parser.add_argument("--output", type=Path, default=REPO / "docs" / "bench_ungated.md")
    parser.add_argument("--images", type=Path, default=None,
                        help="image directory (default: images/ beside the output)")
    args = parser.parse_args(argv)
    args.objects = [o for o in args.objects.split(",") if o]
    args.optimizers = [o for o in args.optimizers.split(",") if o]
    unknown = [o for o in args.optimizers if o not in OPTIMIZERS]
    if unknown:
        parser.error(f"unknown optimizer(s) {unknown}; choose from {list(OPTIMIZERS)}")
    if args.dense < 1 or args.seeds < 1 or args.init < 1 or args.iterations < 0:
        parser.error("--dense, --seeds and --init must be >= 1, --iterations >= 0")
    if args.images is None:
        args.images = args.output.parent / "images"
    return args


def log(message: str) -> None:
    """One progress line on stdout, flushed."""
    print(f"[{time.strftime('%H:%M:%S')}] {message}", flush=True)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write the page."""
    from graspbo.store import RunStore

    args = parse_args(argv)
    start = time.perf_counter()
    load_at_start = os.getloadavg()
    selected = {k: OPTIMIZERS[k] for k in args.optimizers}
    skipped = {k: e.missing() for k, e in selected.items() if e.missing()}
    for key, modules in skipped.items():
        log(f"skipping {selected[key].label}: {', '.join(modules)} not installed")
    active = {k: e for k, e in selected.items() if k not in skipped}
    n_trials = args.init + args.iterations
    args.store.parent.mkdir(parents=True, exist_ok=True)
    problems, results = [], []
    with RunStore(args.store) as store:
        try:
            for name in args.objects:
                bench_problem = open_problem(name, args.mode, ycb_dir=args.ycb_dir)
                problems.append(bench_problem)
                log(f"{name}: executor built in {bench_problem.build_seconds:.2f} s, "
                    f"problem key {bench_problem.key}")
                dense = dense_search(bench_problem, store, args.dense, log=log)
                log(f"{name}: dense best {dense.best_y:.4f} ({dense.reused} reused)")
                results.append(ObjectResult(name, LABELS.get(name, name),
                                            bench_problem.build_seconds, dense, []))
            campaign = "-".join([code_hash(("bo",)), code_hash(("peers",), REPO / "bench"),
                                 *(p.key for p in problems), f"{args.init}+{args.iterations}"])
            cache = RunCache(args.cache, campaign)
            for entry in active.values():
                warm_up(entry, problems[0].dim)
            for seed in range(args.seeds):
                for bench_problem, result in zip(problems, results, strict=True):
                    for key, entry in active.items():
                        run = None if args.no_cache else cache.load(key, result.object, seed)
                        if run is None:
                            run = run_optimizer(bench_problem, entry, seed, n_init=args.init,
                                                n_trials=n_trials)
                            cache.save(run)
                        result.runs.setdefault(key, []).append(run)
                        log(f"seed {seed} {result.object} {key}: best {run.final_best:.4f}, "
                            f"wall {run.wall:.1f} s (sim {sum(run.simulation):.1f}, opt "
                            f"{sum(run.optimizer_seconds):.1f}){' cached' if run.cached else ''}")
            throughput = []
            for bench_problem in problems:
                if args.mode == "free":
                    continue
                log(f"throughput {bench_problem.object}: free hand, "
                    f"{args.throughput_points} points")
                free = open_problem(bench_problem.object, "free", ycb_dir=args.ycb_dir)
                try:
                    throughput.append(sobol_throughput(free, args.throughput_points))
                finally:
                    free.close()
            from grasp_peers.throughput import Throughput

            for bench_problem, result in zip(problems, results, strict=True):
                throughput.append(Throughput(f"{args.mode}, {bench_problem.object} (dense)",
                                             result.dense.seconds, result.dense.feasible))
            profile = None
            if not args.no_profile and "bo-mcmc" in active:
                log("profiling one graspbo BO (MCMC) run")
                profile = profile_run(problems[0], active["bo-mcmc"], 0, n_init=args.init,
                                      n_trials=n_trials)
            for bench_problem, result in zip(problems, results, strict=True):
                result.repeats = repeat_check(bench_problem, result.dense)
        finally:
            for bench_problem in problems:
                bench_problem.close()
    bench = BenchResults(
        machine=machine_description(load_at_start), versions=versions(),
        settings={"mode": args.mode, "n_init": args.init, "iterations": args.iterations,
                  "seeds": f"0..{args.seeds - 1}", "ycb_dir": args.ycb_dir,
                  "command": " ".join(["python -m grasp_peers", *(argv or sys.argv[1:])])},
        objects=results, skipped=skipped, throughput=throughput, profile=profile,
        seconds=time.perf_counter() - start,
    )
    write_page(bench, args.output, args.images)
    log(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
