"""The grasp optimization loop: optimizer x grasp problem -> trials -> run store; resume."""

from graspbo.optimize.checked_run import CheckedRun, run_and_check
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.loop import LoopResult, RunConflictError, run_loop
from graspbo.optimize.problem import EvaluatedPoint, GraspProblem, make_optimizer
from graspbo.optimize.summary import first_trial_above, summarize

__all__ = [
    "CheckedRun",
    "EvaluatedPoint",
    "GraspProblem",
    "LoopResult",
    "OptimizeConfig",
    "RunConflictError",
    "first_trial_above",
    "make_optimizer",
    "run_and_check",
    "run_loop",
    "summarize",
]
