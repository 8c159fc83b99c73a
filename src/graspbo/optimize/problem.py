"""A grasp problem: the executor, the pose space and the evaluation function of one config."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graspbo.bo import BayesianOptimizer, RandomSearch, SobolSearch
from graspbo.bo.base import AskTellOptimizer
from graspbo.choices import GATED_STRATEGIES
from graspbo.executor import ClosingQueries, Executor, StartQueries, SurfaceQueries
from graspbo.objective import Evaluation, PoseSpace, records_force_closure
from graspbo.optimize.config import OptimizeConfig
from graspbo.optimize.parts import SearchSpec
from graspbo.optimize.space import decode_pose, decode_poses, make_pose_space
from graspbo.outcome import GraspOutcome, GraspPose
from graspbo.sim.objects.units import graspable_size, units_hint
from graspbo.store import TrialRecord
from graspbo.world import PerturbationSpec, WorldSpec, build_world

#: Max-norm distance on the unit cube that a gated search's proposals keep from every executed
#: trial until one closes the hand: 1-3 mm of palm position (the boxes are 0.1-0.3 m a side)
#: and 3.6 degrees of roll, under the perturbation model's execution error (5 mm, 0.05 rad), so
#: a finer step cannot decide whether a real hand closes.
PLATEAU_SPACING = 0.01


def plateau_spacing(search: SearchSpec, trials: Sequence[TrialRecord]) -> float:
    """The spacing (see :attr:`BayesianOptimizer.spacing`) of the next proposal of the search
    ``search`` after ``trials``.

    Until a trial reaches force closure the objective only counts contacts (the Contact and
    Approximation Rewards' plateau), and a model fitted to it, nearly interpolating, proposes
    point after point within a millimetre or two of the best touching pose. A gated search
    then keeps :data:`PLATEAU_SPACING` from its trials, which spreads those proposals over the
    plateau; after the first closure, and for the paper's plain BO, it is 0.
    """
    if search.strategy not in GATED_STRATEGIES or any(records_force_closure(t.components)
                                                      for t in trials):
        return 0.0
    return PLATEAU_SPACING


@dataclass(frozen=True)
class EvaluatedPoint:
    """One executed and scored point."""

    pose: GraspPose
    outcome: GraspOutcome
    evaluation: Evaluation
    seconds: float


def size_warning(lower: np.ndarray, upper: np.ndarray, finger_length: float,
                 scale: float = 1.0) -> str | None:
    """A one-line warning when the object (loaded with ``scale``) is far outside the hand's
    size (:func:`graspbo.sim.objects.units.graspable_size`), naming the likely ``--scale``
    (:func:`~graspbo.sim.objects.units.units_hint`) when a common unit explains it; else
    ``None``."""
    extent = float(np.max(np.asarray(upper) - np.asarray(lower)))
    if graspable_size(extent, finger_length):
        return None
    hint = units_hint(extent, finger_length, scale)
    return (f"the object is {extent:.3f} m across, {extent / finger_length:.1f} times the "
            f"hand's finger length ({finger_length:.3f} m): "
            + (hint if hint is not None else "it may be the wrong object or size"))


def make_optimizer(search: SearchSpec, pose_space: PoseSpace,
                   problem: GraspProblem | None = None) -> AskTellOptimizer:
    """The optimizer of the search ``search`` over ``pose_space.space`` (always maximizing y).

    With ``problem`` and the ``"graspbo"`` strategy, the optimizer gets the executor's cheap
    feasibility check as a known constraint (no trial on a pose it rejects) and the
    surface-reach prior (:meth:`GraspProblem.reach_gap`) for its initial design and for the
    trials after a design that touched nothing; the ``"paper"`` strategy spends a trial, scored
    0, on every infeasible pose as the paper does. No strategy's kernel treats the roll as a
    circle (``periodic``): measured on the search benchmark it bought nothing
    (docs/benchmarks.md).
    """
    space = pose_space.space
    gated = problem is not None and search.strategy in GATED_STRATEGIES
    feasible = problem.feasible if gated and problem is not None else None
    preference = (problem.reach_gap if gated and problem is not None
                  and isinstance(problem.executor, SurfaceQueries) else None)
    noise = None
    if search.strategy == "robust" and search.optimizer == "bo":
        # The pose error of the perturbed world the robustness check lifts in.
        spec = PerturbationSpec()
        noise = pose_noise(pose_space, spec.position_error, spec.yaw_error)
    if search.optimizer == "random":
        return RandomSearch(space, seed=search.seed, direction="maximize", feasible=feasible)
    if search.optimizer == "sobol":
        return SobolSearch(space, seed=search.seed, direction="maximize", feasible=feasible)
    return BayesianOptimizer(space, n_init=search.n_init, seed=search.seed,
                             direction="maximize", hyperparameters=search.hyperparameters,
                             feasible=feasible, preference=preference, input_noise=noise)


def pose_noise(pose_space: PoseSpace, position_error: float,
               yaw_error: float) -> tuple[float, ...]:
    """Standard deviations of a placement error in the pose space's unit-cube coordinates.

    An object displaced by ``position_error`` per horizontal axis and turned by ``yaw_error``
    about its vertical axis moves a palm at distance r from that axis by about
    ``hypot(position_error, r yaw_error)`` horizontally and turns it by ``yaw_error`` (about
    the approach axis for a grasp from above, the roll). The box's half-width stands for r;
    z and the stiffness are not perturbed.
    """
    space = pose_space.space
    width = space.upper - space.lower
    radius = 0.5 * float(np.hypot(*(pose_space.bounds_upper - pose_space.bounds_lower)[:2]))
    horizontal = float(np.hypot(position_error, radius * yaw_error))
    sd = [horizontal / width[0], horizontal / width[1], 0.0, yaw_error / width[3]]
    sd += [0.0] * (space.dim - 4)
    return tuple(sd)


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
        self._other_worlds: dict[str, Executor] = {}
        self.executor = executor if executor is not None else build_world(config.world)
        lower, upper = self.executor.object_bounds
        self.size_warning = size_warning(lower, upper, self.executor.finger_length,
                                         config.scale)
        #: Seconds spent in feasibility checks and the surface prior (asked by the optimizer,
        #: recorded apart from its own time).
        self.check_seconds = 0.0
        self.pose_space = make_pose_space(config.space, lower, upper,
                                          self.executor.object_center,
                                          self.executor.finger_length)
        scoring = config.scoring
        self.references = self.executor.metric_references(scoring.friction, scoring.cone_edges)
        self.evaluate_outcome = scoring.evaluation(self.references)

    def decode(self, x: np.ndarray) -> GraspPose:
        """The palm pose of ``x``, with the configured stiffness when it is not optimized."""
        return decode_pose(self.pose_space, x, self.config.stiffness)

    def decode_many(self, points: np.ndarray) -> list[GraspPose]:
        """The palm poses of the stack ``points (n, d)``, as :meth:`decode` gives each."""
        return decode_poses(self.pose_space, points, self.config.stiffness)

    @property
    def world(self) -> WorldSpec | None:
        """The spec the executor was built from (``config.world``: another process can build
        the same world), or ``None`` when the executor was given."""
        return self.config.world if self._owns_executor else None

    @property
    def object_source(self) -> str | None:
        """Where the object's geometry comes from (a mesh or URDF file, ``"built-in
        approximation"``...), when the executor is the simulator."""
        from graspbo.sim.executor import SimExecutor

        if isinstance(self.executor, SimExecutor):
            return self.executor.scene.model.source
        return None

    def feasible(self, points: np.ndarray) -> np.ndarray:
        """Which points ``(n, d)`` the gate's cheap checks accept (no physics): the
        executor's feasibility check; where the executor can tell
        (:class:`~graspbo.executor.StartQueries`), an open hand that starts clear of the object
        (a robot cannot be brought to a pose inside it, and a simulator's push out of the
        overlap is no grasp); and, where the executor can sweep its hand's closing
        (:class:`~graspbo.executor.ClosingQueries`), a closing that would come near the object
        (a pose whose fingers would close on air is scored 0 by every objective)."""
        start = time.perf_counter()
        poses = self.decode_many(points)
        accepted = np.array([reason is None for reason in self.executor.check_many(poses)],
                            dtype=bool)
        if isinstance(self.executor, StartQueries) and accepted.any():
            chosen = np.flatnonzero(accepted)
            accepted[chosen] = ~self.executor.starts_in_object([poses[i] for i in chosen])
        if isinstance(self.executor, ClosingQueries) and accepted.any():
            chosen = np.flatnonzero(accepted)
            accepted[chosen] = self.executor.closing_reaches([poses[i] for i in chosen])
        self.check_seconds += time.perf_counter() - start
        return accepted

    def reach_gap(self, points: np.ndarray) -> np.ndarray:
        """How far, metres, each palm of ``points (n, d)`` is beyond the open hand's reach
        (:attr:`~graspbo.executor.SurfaceQueries.open_reach`) from the object along its
        approach axis (<= 0: the open fingers can reach the surface; ``inf`` when the axis
        misses the object): the search's prior score, lower first."""
        assert isinstance(self.executor, SurfaceQueries)  # asked only of one that answers
        start = time.perf_counter()
        distances = self.executor.surface_distances(self.decode_many(points))
        self.check_seconds += time.perf_counter() - start
        gap: np.ndarray = distances - self.executor.open_reach
        return gap

    def evaluate(self, x: np.ndarray, *, lift: bool = False) -> EvaluatedPoint:
        """Execute the pose of ``x`` and score its outcome."""
        start = time.perf_counter()
        pose = self.decode(x)
        outcome = self.executor.execute(pose, lift=lift)
        evaluation = self.evaluate_outcome(outcome)
        return EvaluatedPoint(pose, outcome, evaluation, time.perf_counter() - start)

    def world_of(self, spec: WorldSpec) -> Executor:
        """Another world of this problem (the check's, in another engine), built once and
        closed with the problem."""
        world = self._other_worlds.get(spec.key)
        if world is None:
            world = build_world(spec)
            self._other_worlds[spec.key] = world
        return world

    def close(self) -> None:
        """Release the executor when this problem built it, and the other worlds it built."""
        while self._other_worlds:
            _key, world = self._other_worlds.popitem()
            world.close()
        if self._owns_executor:
            self.executor.close()

    def __enter__(self) -> GraspProblem:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
