"""Short seeded grasp optimizations whose trials are pinned in ``data/reference_trials.json``.

The reference file was last written after the acquisition polish became a batched Newton method
(which changes the proposals, not the simulator);
``test_reference_runs.py`` replays each layer of those trials (poses scored, proposals made from
the pinned history, the top grasp's lift) and checks they still agree. Rewrite the
file with ``python tests/regression/reference_runs.py`` only when a change of behaviour is
intended, and say so in the commit.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.problem import make_optimizer
from graspbo.sim.executor import top_grasp_pose

REFERENCE = Path(__file__).with_name("data") / "reference_trials.json"

#: The pinned runs: built-in object approximations (no YCB files needed), both mounts; the
#: paper's w2 = 1, the weights the references were first written with.
PAPER_WEIGHTS = (0.0, 1.0, 0.0, 0.0)
CASES = {
    "free_mustard": dict(object="mustard_bottle", mode="free", n_init=6, iterations=3, seed=4,
                         weights=PAPER_WEIGHTS),
    "arm_chips_can": dict(object="chips_can", mode="arm", n_init=6, iterations=3, seed=2,
                          weights=PAPER_WEIGHTS),
}


def case_config(settings: dict[str, object]) -> OptimizeConfig:
    """The run settings of a case: built-in objects, no lift test of the best grasp."""
    return OptimizeConfig(**settings, ycb_dir=None, lift_best=False)  # type: ignore[arg-type]


def top_grasp(problem: GraspProblem) -> dict[str, object]:
    """The components and lift of a grasp of the problem's object from above."""
    outcome = problem.executor.execute(top_grasp_pose(problem.executor), lift=True)
    assert outcome.lift is not None
    return {"components": problem.evaluate_outcome(outcome).as_dict(),
            "lift": {"success": outcome.lift.success, "rise": outcome.lift.rise,
                     "slip": outcome.lift.slip, "reason": outcome.lift.reason}}


def run_case(settings: dict[str, object]) -> dict[str, object]:
    """Ask, evaluate and tell the case's full budget (every trial's x, y and components), then
    grasp the object from above with a lift test (which the short run may not reach)."""
    config = case_config(settings)
    trials = []
    with GraspProblem(config) as problem:
        optimizer = make_optimizer(config.search, problem.pose_space)
        for _ in range(config.n_trials):
            x = optimizer.ask()
            point = problem.evaluate(x)
            optimizer.tell(x, point.evaluation.y)
            trials.append({"x": [float(v) for v in x], "y": point.evaluation.y,
                           "components": point.evaluation.as_dict()})
        top = top_grasp(problem)
    return {"trials": trials, "top_grasp": top}


def main() -> None:
    """Write the reference file from the code as it is."""
    data = {name: run_case(settings) for name, settings in CASES.items()}
    REFERENCE.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    print(f"wrote {REFERENCE}", file=sys.stderr)


if __name__ == "__main__":
    main()
