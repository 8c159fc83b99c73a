"""A run's settings in parts, each with one job: the search, the scoring and the answer's check.

The world a run optimizes in is the fourth part, :class:`graspbo.world.WorldSpec`.
:class:`graspbo.optimize.OptimizeConfig` (what a run stores) gives its parts as properties; the
service's studies compose the same search and scoring parts over a world they do not simulate,
so the optimizer and the evaluation function are built from one definition for both.
"""

from __future__ import annotations

from dataclasses import dataclass

from graspbo.choices import (
    OPTIMIZERS,
    SPACES,
    STRATEGIES,
    CheckTest,
    ContactCount,
    ObjectiveKind,
    OptimizerKind,
    SpaceKind,
    Strategy,
)
from graspbo.grasp import DEFAULT_CONE_EDGES, DEFAULT_FRICTION, QualityWeights
from graspbo.grasp.normalization import MetricReferences
from graspbo.objective import DEFAULT_ALPHA, EvaluationFunction, make_evaluation

#: How the Bayesian optimizer may learn its GP hyperparameters.
HYPERPARAMETERS = ("mcmc", "map", "ml2")
#: Largest seed: NumPy's generators take seeds in [0, 2**32 - 1] (the service's bound too).
MAX_SEED = 2**32 - 1


def _integer(value: object, low: int, high: int | None = None) -> bool:
    return (not isinstance(value, bool) and isinstance(value, int | float)
            and int(value) == value and low <= value and (high is None or value <= high))


@dataclass(frozen=True)
class SearchSpec:
    """How the pose space is searched.

    Parameters
    ----------
    strategy : {"graspbo", "robust", "paper"}
        The search policy (gated or not, unscented or not).
    optimizer : {"bo", "random", "sobol"}
        graspbo's Bayesian optimizer or a baseline.
    hyperparameters : {"mcmc", "map", "ml2"}
        How the Bayesian optimizer learns its GP hyperparameters.
    space : {"pose", "pose+stiffness"}
        The optimized parameters.
    n_init, iterations : int
        The budget: initial design and optimizer-proposed trials.
    seed : int
        Seed of every random choice of the search.
    """

    strategy: Strategy
    optimizer: OptimizerKind
    hyperparameters: str
    space: SpaceKind
    n_init: int
    iterations: int
    seed: int

    def __post_init__(self) -> None:
        for name, value, allowed in (("strategy", self.strategy, STRATEGIES),
                                     ("optimizer", self.optimizer, OPTIMIZERS),
                                     ("hyperparameters", self.hyperparameters, HYPERPARAMETERS),
                                     ("space", self.space, SPACES)):
            if value not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
        if not _integer(self.n_init, 1):
            raise ValueError(f"init must be an integer >= 1, got {self.n_init}")
        if not _integer(self.iterations, 0):
            raise ValueError(f"iterations must be an integer >= 0, got {self.iterations}")
        if not _integer(self.seed, 0, MAX_SEED):
            raise ValueError(f"seed must be an integer from 0 to {MAX_SEED}, got {self.seed}")

    @property
    def n_trials(self) -> int:
        """The whole budget."""
        return self.n_init + self.iterations


@dataclass(frozen=True)
class ScoringSpec:
    """How a grasp is scored: the evaluation function and the friction model it assumes.

    The friction coefficient and the cone's edges are given once here, for both the metric
    references (:meth:`graspbo.executor.Executor.metric_references`) and the evaluation, so the
    two cannot assume different friction.

    Parameters
    ----------
    objective : {"gr", "ar", "cp", "simple"}
        The evaluation function.
    weights : QualityWeights
        The weights of Q_m.
    contact_count : {"taxels", "contacts"}
        What n_c of the Contact Reward counts.
    alpha : float
        The Approximation Reward's weight.
    friction : float
        Coulomb friction coefficient of the contact model.
    cone_edges : int
        Edges of the linearized friction cone.
    """

    objective: ObjectiveKind
    weights: QualityWeights
    contact_count: ContactCount = "taxels"
    alpha: float = DEFAULT_ALPHA
    friction: float = DEFAULT_FRICTION
    cone_edges: int = DEFAULT_CONE_EDGES

    def evaluation(self, references: MetricReferences) -> EvaluationFunction:
        """The evaluation function, its metrics normalized by ``references`` (which must be
        of :attr:`friction` and :attr:`cone_edges`)."""
        return make_evaluation(self.objective, self.weights, alpha=self.alpha,
                               mu=self.friction, edges=self.cone_edges, references=references,
                               count=self.contact_count)


@dataclass(frozen=True)
class CheckSpec:
    """The answer's check after the budget.

    Parameters
    ----------
    lift : bool
        Lift-test the answer (and check it, with attempts).
    candidates, attempts : int
        The best distinct grasps lifted in the perturbed world, and the lifts of each (0: no
        check).
    extension : int
        Trials added, once, when the check's answer does not lift in every attempt.
    test : {"lift", "transport"}
        What each attempt is: a lift, or a lift and a carry.
    """

    lift: bool
    candidates: int
    attempts: int
    extension: int
    test: CheckTest = "lift"

    @property
    def checking(self) -> bool:
        """Whether the run makes a robustness check."""
        return self.lift and self.attempts > 0


__all__ = ["HYPERPARAMETERS", "MAX_SEED", "CheckSpec", "ScoringSpec", "SearchSpec"]
