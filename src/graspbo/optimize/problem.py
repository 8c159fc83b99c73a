"""A grasp problem: the executor, the pose space and the evaluation function of one config."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from graspbo.bo import BayesianOptimizer, RandomSearch, SobolSearch
from graspbo.grasp import QualityWeights
from graspbo.objective import Evaluation, PoseSpace, make_evaluation
from graspbo.optimize.config import OptimizeConfig
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult

#: Stiffness bounds of the ``pose+stiffness`` space, N·m/rad (CLASH's soft to stiff setting).
STIFFNESS_RANGE = (0.1, 1.0)


class Executor(Protocol):
    """What the loop needs from a grasp executor (simulator or robot adapter)."""

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]: ...

    @property
    def object_center(self) -> np.ndarray: ...

    def execute(self, pose: GraspPose, *, lift: bool = False) -> GraspOutcome: ...

    def lift(self, pose: GraspPose) -> LiftResult: ...

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240) -> bytes: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class EvaluatedPoint:
    """One executed and scored point."""

    pose: GraspPose
    outcome: GraspOutcome
    evaluation: Evaluation
    seconds: float


def make_executor(config: OptimizeConfig) -> Executor:
    """Build the PyBullet executor of ``config`` (free hand or hand on the arm)."""
    if config.mode == "free":
        from graspbo.sim import GraspExecutor

        return GraspExecutor(config.object, sensing=config.sensing, ycb_dir=config.ycb_dir,
                             seed=config.seed)
    from graspbo.sim.arm_executor import ArmExecutor

    return ArmExecutor(config.object, sensing=config.sensing, ycb_dir=config.ycb_dir,
                       seed=config.seed)


def make_optimizer(config: OptimizeConfig, pose_space: PoseSpace) -> Any:
    """The optimizer of ``config`` over ``pose_space.space`` (always maximizing y)."""
    space = pose_space.space
    if config.optimizer == "random":
        return RandomSearch(space, seed=config.seed, direction="maximize")
    if config.optimizer == "sobol":
        return SobolSearch(space, seed=config.seed, direction="maximize")
    return BayesianOptimizer(space, n_init=config.n_init, seed=config.seed,
                             direction="maximize", hyperparameters=config.hyperparameters)


class GraspProblem:
    """Executes and scores points of the pose space of one object.

    Parameters
    ----------
    config : OptimizeConfig
        The run's settings.
    executor : Executor or None
        An executor to use instead of building one from ``config`` (a real robot's adapter, or a
        simulator shared between runs); it is not closed by :meth:`close` then.
    """

    def __init__(self, config: OptimizeConfig, *, executor: Executor | None = None) -> None:
        self.config = config
        self._owns_executor = executor is None
        self.executor = executor if executor is not None else make_executor(config)
        lower, upper = self.executor.object_bounds
        finger_length = getattr(getattr(self.executor, "hand_spec", None), "finger_length", 0.095)
        self.pose_space = PoseSpace(
            lower, upper, self.executor.object_center, finger_length=finger_length,
            stiffness_range=STIFFNESS_RANGE if config.space == "pose+stiffness" else None,
        )
        self.evaluate_outcome = make_evaluation(config.objective, QualityWeights(*config.weights))

    def decode(self, x: np.ndarray) -> GraspPose:
        """The palm pose of ``x``, with the configured stiffness when it is not optimized."""
        pose = self.pose_space.decode(x)
        if pose.stiffness is None and self.config.stiffness is not None:
            pose = GraspPose(pose.position, pose.orientation, stiffness=self.config.stiffness,
                             params=pose.params)
        return pose

    def evaluate(self, x: np.ndarray, *, lift: bool = False) -> EvaluatedPoint:
        """Execute the pose of ``x`` and score its outcome."""
        start = time.perf_counter()
        pose = self.decode(x)
        outcome = self.executor.execute(pose, lift=lift)
        evaluation = self.evaluate_outcome(outcome)
        return EvaluatedPoint(pose, outcome, evaluation, time.perf_counter() - start)

    def close(self) -> None:
        """Release the executor when this problem built it."""
        if self._owns_executor:
            self.executor.close()

    def __enter__(self) -> GraspProblem:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
