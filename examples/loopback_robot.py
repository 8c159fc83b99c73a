"""The paper's optimization on the real robot, with the simulator playing the robot, over HTTP.

This script is the robot's controller: it creates a study from the object's bounding box and
centre (what a depth camera would give), and for each trial asks the server for a palm pose,
executes it in PyBullet with tactile fingertips (:class:`simulated_robot.SimulatedRobot`), and
tells the server the raw report (taxel readings, patch frames, joint angles, flags), which the
server scores with ``y_gr``. Defaults: 5 initial and 25 BO trials, the paper's real-robot
weights, the Pringles can (``chips_can``).

The server is the one at ``--url`` (with the token in ``--token-file``), as a real robot's
controller would use it; without ``--url`` the script starts its own ``graspbo serve`` on a
free loopback port with a fresh token, and stops it at the end.

With ``--compare`` the same optimization also runs in-process (``graspbo.optimize.run_loop``
with the same seed and tactile sensing) and both are reported side by side.

Run:  python examples/loopback_robot.py [--object chips_can] [--init 5] [--iterations 25]
      [--url http://127.0.0.1:8765 --token-file token.txt] [--study NAME] [--compare] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import secrets
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

from simulated_robot import SimulatedRobot

from graspbo.grasp import DEFAULT_CONE_EDGES, DEFAULT_FRICTION
from graspbo.outcome import GraspPose
from graspbo.robot import Client, ServiceCallError, read_token
from graspbo.service import REAL_ROBOT_WEIGHTS
from graspbo.sim import SimExecutor
from graspbo.world import ObjectSpec, WorldSpec, build_world

_READY = re.compile(r"at (http://\S+) ")


def start_server(store: Path, token_file: Path, *, timeout: float = 60.0
                 ) -> tuple[subprocess.Popen[str], str]:
    """Start ``graspbo serve`` on a free loopback port; return the process and its address."""
    process = subprocess.Popen(
        [sys.executable, "-m", "graspbo", "serve", "--store", str(store), "--port", "0",
         "--token-file", str(token_file)],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
    )
    assert process.stderr is not None
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if not line:
            break
        found = _READY.search(line)
        if found:
            return process, found.group(1)
    process.kill()
    raise RuntimeError(f"the server did not start: {line.strip()}")


def pose_from_reply(pose: dict[str, Any]) -> GraspPose:
    """The world-frame pose of an ask reply."""
    world = pose["world"]
    return GraspPose(world["position"], world["orientation"], stiffness=world["stiffness"])


def _references(executor: SimExecutor) -> dict[str, float]:
    """The metric references the simulator computes from the object's mesh (the service would
    otherwise derive them from the bounding box)."""
    references = executor.metric_references(DEFAULT_FRICTION, DEFAULT_CONE_EDGES)
    return {name: getattr(references, name) for name in ("iso", "eps", "vol", "uni")}


def wait_until_up(client: Client, timeout: float = 30.0) -> None:
    """Wait for the server to answer its health check (started in the background a moment
    ago, it may still be importing)."""
    deadline = time.monotonic() + timeout
    while True:
        try:
            client.health()
            return
        except ServiceCallError as error:  # status 0: nothing listening yet
            if error.status != 0 or time.monotonic() > deadline:
                raise
            time.sleep(0.2)


def run_over_http(client: Client, robot: SimulatedRobot, executor: SimExecutor, *,
                  study: str, settings: dict[str, Any], log: Any,
                  extend_budget: bool = False) -> dict[str, Any]:
    """Drive one study to completion; return its trials and best grasp with a lift test.

    An existing study given another budget is refused by the server unless ``extend_budget``.
    """
    lower, upper = executor.object_bounds
    client.create_study(
        study, bounds={"lower": lower.tolist(), "upper": upper.tolist()},
        center=executor.object_center.tolist(), torque_scale=executor.torque_scale,
        hand={"finger_length": executor.hand_spec.finger_length,
              "n_fingers": executor.hand_spec.n_fingers, "taxels": robot.layout.to_dict()},
        references=_references(executor), extend_budget=extend_budget, **settings,
    )
    ys = []
    while True:
        trial = client.ask(study)
        report = robot.execute(pose_from_reply(trial["pose"]))
        told = client.tell(study, trial["trial"], report=report)
        ys.append(told["y"])
        print(f"trial {told['trial']:2d} ({trial['phase']:4s}) y = {told['y']:.4f}  "
              f"best = {told['best']['y']:.4f}", file=log)
        if told["complete"]:
            break
    best = client.best(study)
    lift = executor.lift(pose_from_reply(best["pose"]))
    return {"ys": ys, "best": best, "lift_success": lift.success, "lift_reason": lift.reason}


def run_in_process(executor: SimExecutor, store: Path, settings: dict[str, Any],
                   object_name: str) -> dict[str, Any]:
    """The same optimization with graspbo's in-process loop (for comparison)."""
    from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
    from graspbo.store import RunStore

    config = OptimizeConfig(
        object=object_name, mode="free", objective=settings["objective"],
        weights=tuple(settings["weights"]), n_init=settings["n_init"],
        iterations=settings["iterations"], seed=settings["seed"], sensing="tactile",
        hyperparameters=settings["hyperparameters"], lift_best=False,
        # The service proposes without a feasibility check (it does not know the robot's
        # reachability): compare with the paper's plain search.
        strategy="paper",
    )
    with RunStore(store) as opened:
        result = run_loop(GraspProblem(config, executor=executor), opened, "in-process")
    best = result.best
    return {"ys": [t.y for t in result.trials], "best": {
        "trial": best.index, "y": best.y, "x": list(best.x), "components": best.components}}



def simulated_world(object_name: str, seed: int) -> SimExecutor:
    """The simulated "robot" of the example: the free hand at ``object_name``, sensing through
    its taxels (a real robot reports taxels too), built by the one world factory."""
    executor = build_world(WorldSpec(ObjectSpec(object_name), sensing="tactile", seed=seed))
    assert isinstance(executor, SimExecutor)  # an unperturbed world: the simulator's own
    return executor

@contextmanager
def own_server(directory: Path) -> Iterator[tuple[str, str]]:
    """A ``graspbo serve`` of ``directory / "studies.db"`` with a fresh token, stopped on exit:
    its address and token."""
    token_file = directory / "token.txt"
    token = secrets.token_urlsafe(32)
    token_file.write_text(token + "\n")
    os.chmod(token_file, 0o600)
    server, url = start_server(directory / "studies.db", token_file)
    try:
        yield url, token
    finally:
        server.terminate()
        server.wait(timeout=30)


def run_loopback(*, object_name: str = "chips_can", n_init: int = 5, iterations: int = 25,
                 seed: int = 0, hyperparameters: str = "mcmc", compare: bool = False,
                 url: str | None = None, token_file: Path | None = None,
                 study: str | None = None, workdir: Path | None = None,
                 extend_budget: bool = False, log: Any = sys.stderr) -> dict[str, Any]:
    """Run the whole example; return its summary (see the module docstring).

    ``url`` and ``token_file`` name a running server (default: start one); ``study`` names
    the study (default ``<object>-<seed>``); ``extend_budget`` lets an existing study of that
    name take the budget given here.
    """
    if url is not None and token_file is None:
        raise ValueError("a server at --url needs its --token-file")
    settings = {"objective": "gr", "weights": list(REAL_ROBOT_WEIGHTS), "n_init": n_init,
                "iterations": iterations, "seed": seed, "hyperparameters": hyperparameters}
    with tempfile.TemporaryDirectory() as scratch:
        directory = Path(workdir) if workdir is not None else Path(scratch)
        directory.mkdir(parents=True, exist_ok=True)
        server = (own_server(directory) if url is None
                  else nullcontext((url, read_token(token_file))))
        with server as (address, token), \
                simulated_world(object_name, seed) as executor, \
                Client(address, token=token) as client:
            wait_until_up(client)
            start = time.perf_counter()
            robot = SimulatedRobot(executor)
            http = run_over_http(client, robot, executor, study=study or f"{object_name}-{seed}",
                                 settings=settings, log=log, extend_budget=extend_budget)
            http["wall_time_s"] = time.perf_counter() - start
            summary: dict[str, Any] = {"object": object_name, "url": address, "http": http}
            if compare:
                summary["in_process"] = run_in_process(
                    executor, directory / "in_process.db", settings, object_name)
    return summary


def build_parser() -> argparse.ArgumentParser:
    """The example's command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--object", default="chips_can",
                        help="catalogue object (default chips_can, the Pringles can)")
    parser.add_argument("--init", type=int, default=5, help="initial trials (default 5)")
    parser.add_argument("--iterations", type=int, default=25, help="BO trials (default 25)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hyperparameters", default="mcmc", choices=("mcmc", "map", "ml2"))
    parser.add_argument("--compare", action="store_true",
                        help="also run the in-process optimizer with the same seed")
    parser.add_argument("--url", default=None,
                        help="a running graspbo serve (default: start one on a free port)")
    parser.add_argument("--token-file", type=Path, default=None,
                        help="the token of the server at --url")
    parser.add_argument("--study", default=None, help="study name (default <object>-<seed>)")
    parser.add_argument("--extend-budget", action="store_true",
                        help="an existing study of that name takes the budget given here "
                             "(refused otherwise when it differs)")
    parser.add_argument("--workdir", type=Path, default=None,
                        help="keep the stores (and the own server's token) here (default a "
                             "temporary directory)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    return parser


def main(argv: list[str] | None = None) -> None:
    """Command line of the example."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.url is not None and args.token_file is None:
        parser.error("--url needs --token-file")
    try:
        summary = run_loopback(object_name=args.object, n_init=args.init,
                               iterations=args.iterations, seed=args.seed,
                               hyperparameters=args.hyperparameters, compare=args.compare,
                               url=args.url, token_file=args.token_file, study=args.study,
                               workdir=args.workdir, extend_budget=args.extend_budget)
    except ServiceCallError as error:  # the server refused (a study of another budget...)
        parser.exit(2, f"{parser.prog}: error: {error}\n")
    if args.json:
        print(json.dumps(summary, sort_keys=True))
        return
    http = summary["http"]
    best = http["best"]
    lift = "held" if http["lift_success"] else f"failed ({http['lift_reason']})"
    print(f"over HTTP: {len(http['ys'])} trials in {http['wall_time_s']:.1f} s; best y = "
          f"{best['y']:.4f} (trial {best['trial']}, {best['phase']}), force closure "
          f"{bool(best['components'].get('Q_f'))}, lift test {lift}")
    print(f"best palm pose (world): {best['pose']['world']}")
    if "in_process" in summary:
        local = summary["in_process"]
        print(f"in-process: best y = {local['best']['y']:.4f} (trial {local['best']['trial']})")


if __name__ == "__main__":
    main()
