"""Stored runs written by graspbo's own code, for the dashboard's campaign, robustness and
trial-picture tests: a tiny simulated optimization, a small campaign, and a robustness check
whose lifts follow a script."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from fake_runs import write_run

from graspbo.choices import CheckTest
from graspbo.experiments import CampaignSpec, run_campaign
from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
from graspbo.optimize.cross_check import CrossCheck
from graspbo.optimize.other_engine import OtherEngine
from graspbo.optimize.robustness import RobustnessReport, candidates, check_robustness
from graspbo.optimize.space import make_pose_space
from graspbo.outcome import GraspPose, LiftResult, TransportResult
from graspbo.store import RunStore

#: Names of the simulated run and of the run with a robustness check in the tests' store.
SIM_RUN, CHECKED_RUN = "chips-free", "checked"

#: The tiny simulated run: two trials of the free hand around the built-in chips can.
SIM_CONFIG = OptimizeConfig(object="chips_can", mode="free", n_init=2, iterations=0, seed=0,
                            lift_best=False)

#: The small campaign: Table IV (four metrics, each optimum lifted in the perturbed world) on
#: the chips can, two repetitions of 2 + 1 trials.
CAMPAIGN = CampaignSpec("transfer", name="transfer-tiny", objects=("chips_can",), reps=2,
                        n_init=2, iterations=1, mode="free")

#: A campaign of Table II (a row label, then a column per object): one run of two trials.
OBJECTS_CAMPAIGN = CampaignSpec("objects", name="objects-tiny", objects=("chips_can",), reps=1,
                                n_init=2, iterations=0, mode="free")

#: Lifts of the robustness check's candidates, best first: the second lifts most often.
SCRIPT = ((True, False, True, False, False), (True, True, True, True, False),
          (False, False, False, False, False))


def write_sim_run(store: Path, name: str) -> None:
    """Optimize :data:`SIM_CONFIG` into ``store`` as the run ``name``."""
    with RunStore(store) as writing, GraspProblem(SIM_CONFIG) as problem:
        run_loop(problem, writing, name)


def write_campaign(store: Path, spec: CampaignSpec = CAMPAIGN) -> str:
    """Run the campaign ``spec`` into ``store``; its name."""
    return run_campaign(spec, store).name


#: Lifts of the same candidates in the other engine: the first holds every time there, so
#: with them the first has the most lifts in both engines (7 against 5 and 0).
OTHER_SCRIPT = ((True,) * 5, (True, False, False, False, False), (False,) * 5)


class ScriptedLifts:
    """An executor whose lifts of each pose follow ``script`` (default :data:`SCRIPT`),
    attempt by attempt."""

    def __init__(self, order: list[tuple[float, ...]],
                 script: tuple[tuple[bool, ...], ...] = SCRIPT) -> None:
        self.outcomes = {position: list(lifts) for position, lifts in zip(order, script,
                                                                           strict=True)}

    def lift(self, pose: GraspPose, *, attempt: int = 0) -> LiftResult:
        held = self.outcomes[tuple(pose.position)].pop(0)
        return LiftResult(success=held, rise=0.1 if held else 0.0, slip=0.002,
                          reason=None if held else "dropped")

    def transport(self, pose: GraspPose, *, attempt: int = 0) -> TransportResult:
        """Every lift holds; the script says which carries do."""
        carried = self.outcomes[tuple(pose.position)].pop(0)
        return TransportResult(carried, 0.002 if carried else 0.05, 0.01,
                               None if carried else "slipped", LiftResult(True, 0.1, 0.002))


#: The cross-engine lifts a checked run's summary reports.
CROSS_CHECK = CrossCheck(engine="mujoco", world="free hand, perturbed world", lifts=4,
                         attempts=5, reason=None, failures=["dropped"], seconds=0.5).as_dict()


def write_checked_run(store: Path, name: str, *, summary: bool = True,
                      other: bool = False, test: CheckTest = "lift",
                      n_j: int = 0) -> RobustnessReport:
    """A fake run of 12 trials (each starting with ``n_j`` hand links in the object), its
    robustness check (3 candidates x 5 scripted lifts, or carries for ``test`` transport; with
    ``other``, as many in MuJoCo, scripted by :data:`OTHER_SCRIPT`) and, with ``summary``, its
    ``summary.json`` as ``graspbo optimize`` writes it."""
    from graspbo.store.run_files import files_dir

    with RunStore(store) as writing:
        write_run(writing, name, 12, n_j=n_j)
        trials = writing.trials(name)
        space = make_pose_space("pose", [-0.1, -0.1, 0.0], [0.1, 0.1, 0.1], [0.0, 0.0, 0.05],
                                0.095)
        problem = SimpleNamespace(pose_space=space, config=SimpleNamespace(seed=0), world=None)
        chosen = candidates(problem, trials, 3)  # type: ignore[arg-type]
        order = [tuple(np.asarray(t.pose["position"])) for t in chosen if t.pose]
        problem.executor = ScriptedLifts(order)
        elsewhere = (OtherEngine("mujoco", "free hand, perturbed world",
                                 ScriptedLifts(order, OTHER_SCRIPT)) if other else None)
        report = check_robustness(problem, writing, name, trials,  # type: ignore[arg-type]
                                  count=3, attempts=5, other=elsewhere, test=test)
    if summary:
        folder = files_dir(store, name)
        folder.mkdir(parents=True, exist_ok=True)
        assert report.answer is not None
        (folder / "summary.json").write_text(json.dumps(
            {"run": name, "answer_trial": report.answer.trial,
             "robustness": report.as_dict(), "cross_check": CROSS_CHECK}))
    return report
