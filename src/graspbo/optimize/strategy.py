"""A run's search as one object: the optimizer and the policy the loop applies around it.

:func:`make_search` builds it from a config: graspbo's Bayesian optimizer (:class:`BayesSearch`,
which sets the plateau spacing before each proposal, gives the time of each ask by phase and,
for the robust strategy, the unscented incumbent) or a baseline (:class:`Search`, which has no
such policy). The loop, its replay and the session see only :class:`Search`'s methods.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from graspbo.bo import BayesianOptimizer
from graspbo.bo.base import AskTellOptimizer, Phase
from graspbo.objective import PoseSpace
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.parts import SearchSpec
from graspbo.optimize.problem import make_optimizer, plateau_spacing
from graspbo.store import TrialRecord

if TYPE_CHECKING:
    from graspbo.optimize.problem import GraspProblem

#: Prefix of the keys of a trial's timings that split its ask's optimizer time by phase.
PHASE_PREFIX = "optimizer_"


class Search:
    """A search over the pose space by an ask/tell optimizer, with no policy of its own.

    Parameters
    ----------
    optimizer : AskTellOptimizer
        The optimizer (a baseline: random or Sobol search).
    """

    def __init__(self, optimizer: AskTellOptimizer) -> None:
        self.optimizer = optimizer

    @property
    def next_phase(self) -> Phase:
        """The phase of the next proposal (``"init"`` or ``"bo"``)."""
        return self.optimizer.next_phase

    def ask(self, trials: Sequence[TrialRecord]) -> np.ndarray:
        """The next point to evaluate after ``trials`` (the run's so far)."""
        proposal: np.ndarray = self.optimizer.ask()
        return proposal

    def tell(self, x: np.ndarray, y: float) -> None:
        """Report the outcome ``y`` of the point ``x``."""
        self.optimizer.tell(x, y)

    def tell_stored(self, trials: Sequence[TrialRecord]) -> None:
        """Report stored ``trials`` at once, without asking (their data only)."""
        if trials:
            self.optimizer.tell(np.array([t.x for t in trials]), np.array([t.y for t in trials]))

    def ask_phases(self) -> dict[str, float]:
        """Seconds of the last ask by phase, keyed ``optimizer_*`` (none for a baseline)."""
        return {}

    def incumbent(self, trials: Sequence[TrialRecord]) -> int | None:
        """Index of the trial the search itself takes for its answer, when it has an opinion
        beside the highest y (``None``)."""
        return None


class BayesSearch(Search):
    """graspbo's Bayesian optimization: before each proposal the plateau spacing of
    :func:`graspbo.optimize.problem.plateau_spacing`; with input noise, the unscented
    incumbent as its answer.

    Parameters
    ----------
    optimizer : BayesianOptimizer
        The optimizer.
    search : SearchSpec
        The run's search (its strategy decides the spacing).
    """

    def __init__(self, optimizer: BayesianOptimizer, search: SearchSpec) -> None:
        super().__init__(optimizer)
        self.bayes = optimizer
        self.spec = search

    def ask(self, trials: Sequence[TrialRecord]) -> np.ndarray:
        self.bayes.spacing = plateau_spacing(self.spec, trials)
        return super().ask(trials)

    def ask_phases(self) -> dict[str, float]:
        """The last ask's time by phase (:attr:`BayesianOptimizer.ask_timings`), without the
        feasibility checks, which the trial's ``checks`` time counts."""
        return {PHASE_PREFIX + name: seconds for name, seconds in self.bayes.ask_timings.items()
                if name != "feasibility"}

    def incumbent(self, trials: Sequence[TrialRecord]) -> int | None:
        """The trial nearest the unscented incumbent (``None`` without input noise)."""
        if not (self.bayes.settings.input_noise and trials):
            return None
        x, _, _ = self.bayes.robust_best()
        gaps = [float(np.abs(np.asarray(t.x) - x).max()) for t in trials]
        return trials[int(np.argmin(gaps))].index


def make_search(config: OptimizeConfig, pose_space: PoseSpace,
                problem: GraspProblem | None = None) -> Search:
    """The search of ``config`` over ``pose_space`` (the optimizer of
    :func:`graspbo.optimize.problem.make_optimizer`, in its policy)."""
    optimizer = make_optimizer(config.search, pose_space, problem)
    if isinstance(optimizer, BayesianOptimizer):
        return BayesSearch(optimizer, config.search)
    return Search(optimizer)


__all__ = ["PHASE_PREFIX", "BayesSearch", "Search", "make_search"]
