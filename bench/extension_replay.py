"""What continuing a live run saves: the replay a resumed extension used to pay.

A run whose answer does not lift in every attempt is extended (``--extend N``). Until the run
became a session (``graspbo.optimize.loop.RunSession``), the extension resumed the run from
the store, which replays every stored trial into a fresh optimizer (an ask before each tell,
the whole run's optimizer time again); the session continues the live search instead. This
benchmark makes a default-budget free-hand run per object and seed (20 + 50 trials, real
physics), then measures, on the same stored trials:

* the replay the old extension paid: a fresh search told the 70 trials the way a resume does;
* the first extension ask of each path: the live session's, and the replayed search's.

Run: ``python bench/extension_replay.py [--objects mustard_bottle,ycb_mug] [--seeds 0,1]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from grasp_peers.machine import machine_description  # noqa: E402  (bench/ is on sys.path)
from graspbo.optimize import GraspProblem, OptimizeConfig  # noqa: E402
from graspbo.optimize.loop import RunSession, replay  # noqa: E402
from graspbo.optimize.strategy import make_search  # noqa: E402
from graspbo.store import RunStore  # noqa: E402


def measure(obj: str, seed: int) -> dict[str, float]:
    """Seconds of the replay an extension of one run used to pay, and of the first extension
    ask with and without it."""
    config = OptimizeConfig(object=obj, mode="free", seed=seed, lift_best=False)
    with tempfile.TemporaryDirectory() as scratch, RunStore(Path(scratch) / "r.db") as store, \
            GraspProblem(config) as problem:
        session = RunSession.open(problem, store, "r", resume=False)
        start = time.perf_counter()
        session.run_to(config.n_trials)
        run_seconds = time.perf_counter() - start
        optimizer_seconds = sum(t.timings.get("optimizer", 0.0) for t in session.trials)
        start = time.perf_counter()
        session.search.ask(session.trials)  # the live session's next ask
        live_ask = time.perf_counter() - start
        fresh = make_search(config, problem.pose_space, problem)
        start = time.perf_counter()
        replay(fresh, session.trials)
        replay_seconds = time.perf_counter() - start
        start = time.perf_counter()
        fresh.ask(session.trials)
        replayed_ask = time.perf_counter() - start
    return {"run": run_seconds, "optimizer": optimizer_seconds, "replay": replay_seconds,
            "live ask": live_ask, "replayed ask": replayed_ask}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", default="mustard_bottle,ycb_mug")
    parser.add_argument("--seeds", default="0,1")
    args = parser.parse_args()
    load = os.getloadavg()
    rows = [(obj, seed, measure(obj, seed)) for obj in args.objects.split(",")
            for seed in (int(s) for s in args.seeds.split(","))]
    print("| object | seed | run s (70 trials) | its optimizer s | replay an extension paid s "
          "| extension's 1st ask, live s | after the replay s |")
    print("|---|---|---|---|---|---|---|")
    for obj, seed, row in rows:
        print(f"| {obj} | {seed} | {row['run']:.1f} | {row['optimizer']:.2f} | "
              f"{row['replay']:.2f} | {row['live ask']:.3f} | {row['replayed ask']:.3f} |")
    share = statistics.median(r["replay"] / r["optimizer"] for _, _, r in rows)
    print(f"\nmedian replay / the run's own optimizer time: {share:.2f}")
    print(f"machine: {machine_description(load)}")


if __name__ == "__main__":
    main()
