"""The validated settings of one grasp optimization, stored with the run as JSON."""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from graspbo.choices import (
    CHECK_TESTS,
    CONTACT_COUNTS,
    DEFAULT_ITERATIONS,
    DEFAULT_N_INIT,
    OBJECTIVES,
    CheckTest,
    ContactCount,
    Mode,
    ObjectiveKind,
    OptimizerKind,
    SensingKind,
    SpaceKind,
    Strategy,
)
from graspbo.grasp import LIFT_WEIGHTS, QualityWeights
from graspbo.optimize.parts import CheckSpec, ScoringSpec, SearchSpec
from graspbo.robots.catalogue import DEFAULT_ROBOT, robot_key
from graspbo.world.spec import Engine, ObjectSpec, RobotSpec, WorldSpec

#: Largest finger stiffness of a run, N·m/rad: the simulated hand's closing law was checked to
#: settle at the default time step up to about 2 (CLASH spans 0.1, soft, to 1.0, stiff).
MAX_STIFFNESS = 2.0


@dataclass(frozen=True)
class OptimizeConfig:
    """Everything that determines a grasp optimization run.

    The defaults reproduce the paper's simulated setting: the mustard bottle, the hand on the
    arm (full model), ``y_gr`` with ``w2 = 1`` (Q_eps), 20 initial and 50 BO trials, ideal
    contact sensing.

    Parameters
    ----------
    object : str
        Catalogue name or path to a URDF / mesh file.
    mode : {"free", "arm"}
        Free-floating hand or hand on the 7-DoF arm over the workbench.
    objective : {"gr", "ar", "cp", "simple"}
        Evaluation function: ``y_gr`` (Eq. 6), ``y_ar`` (Eq. 8), the collision-penalty baseline,
        ``y_simple`` (Eq. 7).
    weights : tuple of 4 or 5 floats, or ()
        Q_m weights (w1 iso, w2 eps, w3 vol, w4 uni, and w5 sup when given), non-negative,
        summing to 1. Empty (the default): the strategy's, the paper's w2 = 1 for ``"paper"``
        and :data:`graspbo.grasp.LIFT_WEIGHTS`, learned from lifts, for graspbo's searches.
    n_init, iterations : int
        Initial-design size and number of optimizer-proposed trials after it.
    seed : int
        Seed of the optimizer (the initial design and every random choice it makes), in
        ``[0, MAX_SEED]``.
    sensing : {"ideal", "tactile"}
        Contacts scored from the simulator's ground truth or from the taxel readings.
    stiffness : float or None
        Finger joint stiffness, N·m/rad, in ``(0, MAX_STIFFNESS]``; ``None`` keeps the hand's
        default.
    space : {"pose", "pose+stiffness"}
        The paper's 4-D pose, or the pose plus the stiffness as a fifth parameter.
    optimizer : {"bo", "random", "sobol"}
        graspbo's Bayesian optimizer, or a baseline.
    hyperparameters : {"mcmc", "map", "ml2"}
        How the BO engine learns its GP hyperparameters.
    ycb_dir : str or None
        Directory of YCB models; ``None`` uses ``GRASPBO_YCB_DIR`` or built-in approximations.
    lift_best : bool
        Run a lift test of the best grasp at the end.
    scale : float
        Uniform scale of the object (e.g. 0.001 for a mesh in millimetres), default 1.
    object_pose : (x, y, yaw)
        Where the object is put on the table before it settles: its bounding box centred at
        world (x, y) metres, turned by yaw radians; default (0, 0, 0).
    engine : {"pybullet", "mujoco"}
        The physics engine the run's world is built in (:data:`graspbo.world.ENGINES`),
        default PyBullet.
    cross_check : bool
        Check the grasps in the other engine too, default on (with ``lift_best``): the
        robustness check lifts its candidates in the other engine's perturbed world as well
        and answers with the one of most lifts in both (:mod:`graspbo.optimize.robustness`),
        and the answer is lifted there again at fresh placements
        (:mod:`graspbo.optimize.cross_check`).
    check_test : {"lift", "transport"}
        What the robustness check makes of each attempt: a lift (default), or a lift and a
        carry (:mod:`graspbo.sim.transport`).
    robot : str
        The robot: a built-in name (:func:`graspbo.robots.builtin_robots`; default
        ``"clash"``, the paper's CLASH on the KUKA iiwa) or a robot description file (stored
        as its absolute path, :func:`graspbo.robots.catalogue.robot_key`).
    robustness_candidates, robustness_attempts : int
        After the run, the best ``robustness_candidates`` distinct grasps (force-closure
        ones first, then those that touch the object) are lifted ``robustness_attempts``
        times each in a perturbed world and the one lifting most often is the answer
        (default 5 and 5; attempts 0 skips the check; no check without ``lift_best``).
    robustness_extension : int
        Trials the run continues for (at most its budget), once, when the check's answer does
        not lift in every attempt (or no trial touched the object); the check is then made again
        (default 0: never; :mod:`graspbo.optimize.checked_run`).
    strategy : {"graspbo", "robust", "paper"}
        ``"graspbo"`` (default): the optimizer asks the executor's cheap feasibility check
        before proposing a pose (a trial is an executed grasp) and starts from poses aimed at
        the object within the open hand's reach; ``"robust"``: the same with unscented EI over
        the perturbation model's pose error (:func:`graspbo.optimize.problem.pose_noise`),
        whose unscented incumbent leads the robustness check's candidates; ``"paper"``: plain
        BO as in the paper, an infeasible pose costs a trial and scores 0.
    contact_count : {"taxels", "contacts"}
        What n_c of the Contact Reward counts: active taxels (default) or fingertips in contact
        (:mod:`graspbo.objective.evaluation`).
    executions : int or None
        The run's execution budget, when it has one: its trials, the check's lifts and the lift
        test together make at most this many grasps (:func:`for_executions` splits it);
        ``None`` (default): no such bound.
    """

    object: str = "mustard_bottle"
    mode: Mode = "arm"
    objective: ObjectiveKind = "gr"
    weights: tuple[float, ...] = ()
    n_init: int = DEFAULT_N_INIT
    iterations: int = DEFAULT_ITERATIONS
    seed: int = 0
    sensing: SensingKind = "ideal"
    stiffness: float | None = None
    space: SpaceKind = "pose"
    optimizer: OptimizerKind = "bo"
    hyperparameters: str = "mcmc"
    ycb_dir: str | None = None
    lift_best: bool = True
    extra: dict[str, Any] = field(default_factory=dict)
    contact_count: ContactCount = "taxels"
    strategy: Strategy = "graspbo"
    robustness_candidates: int = 5
    robustness_attempts: int = 5
    robustness_extension: int = 0
    scale: float = 1.0
    object_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    engine: Engine = "pybullet"
    cross_check: bool = True
    check_test: CheckTest = "lift"
    robot: str = DEFAULT_ROBOT
    executions: int | None = None

    def __post_init__(self) -> None:
        _choice("objective", self.objective, OBJECTIVES)
        _choice("contact_count", self.contact_count, CONTACT_COUNTS)
        _choice("check test", self.check_test, CHECK_TESTS)
        for name in ("robustness_candidates", "robustness_attempts", "robustness_extension"):
            value = getattr(self, name)
            if isinstance(value, bool) or int(value) != value or value < 0:
                raise ValueError(f"{name.replace('_', ' ')} must be an integer >= 0, got "
                                 f"{value}")
        object.__setattr__(self, "robot", robot_key(self.robot))
        # the parts check the object, its placement, the engine, the sensing (world) and the
        # budget, the seed and the search's choices (search)
        object.__setattr__(self, "object_pose", self.world.object.placement)
        _ = self.search
        check_stiffness(self.stiffness)
        weights = self.weights or default_weights(self.strategy)
        object.__setattr__(self, "weights", tuple(float(w) for w in weights))
        QualityWeights.of(self.weights)  # raises a ValueError naming what is wrong
        if self.executions is not None:
            self._check_executions()

    def _check_executions(self) -> None:
        """Raise a ``ValueError`` when the run could make more grasps than its budget."""
        budget = self.executions
        if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
            raise ValueError(f"executions must be a positive integer, got {budget}")
        if not self.lift_best:
            raise ValueError("an execution budget counts the check and the lift test: it "
                             "needs the lift test (leave out --no-lift)")
        if self.executions_at_most > budget:
            raise ValueError(f"{self.n_trials} trials, a check of up to "
                             f"{self.robustness_candidates} x {self.robustness_attempts} "
                             f"lifts, {extension_trials(self)} extension trials and the lift "
                             f"test make up to {self.executions_at_most} grasps, over the "
                             f"budget of {budget} executions")

    @property
    def executions_at_most(self) -> int:
        """The most grasps the run can make: trials, the check's lifts and the lift test (with
        an extension, its trials and a second check of as many new candidates)."""
        if not (self.lift_best and self.robustness_attempts > 0):
            return self.n_trials + int(self.lift_best)
        checks = 2 if self.robustness_extension else 1
        return (self.n_trials + 1 + extension_trials(self)
                + checks * self.robustness_candidates * self.robustness_attempts)

    @property
    def n_trials(self) -> int:
        """Total number of trials of the run."""
        return self.n_init + self.iterations

    @property
    def world(self) -> WorldSpec:
        """The world the run optimizes in (:func:`graspbo.world.build_world` builds it)."""
        return WorldSpec(
            object=ObjectSpec(source=self.object, scale=self.scale, placement=self.object_pose,
                              ycb_dir=self.ycb_dir),
            robot=RobotSpec(name=self.robot, mount=self.mode), engine=self.engine,
            sensing=self.sensing, seed=self.seed)

    @property
    def search(self) -> SearchSpec:
        """How the run searches (strategy, optimizer, budget, seed)."""
        return SearchSpec(self.strategy, self.optimizer, self.hyperparameters, self.space,
                          self.n_init, self.iterations, self.seed)

    @property
    def scoring(self) -> ScoringSpec:
        """How the run scores its grasps (the evaluation function and its friction model)."""
        return ScoringSpec(self.objective, QualityWeights.of(self.weights), self.contact_count)

    @property
    def check(self) -> CheckSpec:
        """How the run checks its answer."""
        return CheckSpec(self.lift_best, self.robustness_candidates, self.robustness_attempts,
                         self.robustness_extension, self.check_test)

    def stored(self) -> dict[str, Any]:
        """The config as a run stores it: its fields, its ``kind`` and its ``world``
        (:meth:`from_dict` reads it back)."""
        return {"kind": "optimize", **asdict(self), "world": self.world.as_dict()}

    def to_json(self) -> str:
        """Serialize to a JSON string (stable key order)."""
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> OptimizeConfig:
        """Rebuild from :meth:`to_json`'s or :meth:`stored`'s content (the ``kind`` and the
        ``world``, which the fields determine, are skipped)."""
        data = {key: value for key, value in data.items() if key not in ("kind", "world")}
        data["weights"] = tuple(data.get("weights", ()))
        data["object_pose"] = tuple(data.get("object_pose", cls.object_pose))
        return cls(**data)

    def problem_differences(self, other: OptimizeConfig) -> str:
        """What keeps ``other`` from continuing this run, as :func:`settings_differences`
        words it (empty when it may: only the budget and the answer's check differ)."""
        mine, theirs = asdict(self), asdict(other)
        for key in ("iterations", "lift_best", "robustness_candidates", "robustness_attempts",
                    "robustness_extension", "cross_check", "check_test", "executions"):
            mine.pop(key)
            theirs.pop(key)
        return settings_differences(mine, theirs)


def for_executions(executions: int, **fields: Any) -> OptimizeConfig:
    """The config of a run of ``executions`` grasps in all: the budget split between trials,
    the check and the lift test as :func:`graspbo.optimize.budget.split_executions` measures
    it, no extension; ``fields`` give the rest.

    Raises
    ------
    ValueError
        A budget too small, or ``fields`` that set the budget or the check themselves.
    """
    from graspbo.optimize.budget import split_executions

    given = sorted(set(fields) & {"n_init", "iterations", "robustness_candidates",
                                  "robustness_attempts", "robustness_extension"})
    if given:
        raise ValueError(f"an execution budget sets the trials and the check itself: leave out "
                         f"{', '.join(given)}")
    split = split_executions(executions)
    return OptimizeConfig(n_init=split.n_init, iterations=split.iterations,
                          robustness_candidates=split.candidates,
                          robustness_attempts=split.attempts, robustness_extension=0,
                          executions=split.executions, **fields)


def extension_trials(config: OptimizeConfig) -> int:
    """Trials an extension adds: ``config.robustness_extension``, at most the run's budget (a
    short run is not made several times longer)."""
    return min(config.robustness_extension, config.n_trials)


def settings_differences(stored: Mapping[str, Any], given: Mapping[str, Any]) -> str:
    """The settings on which a stored record and a new one differ, for an error message.

    Returns
    -------
    str
        ``'seed 7 (now 9), object "mug" (now "ycb_mug")'``: each differing key with its stored
        value and, in brackets, the given one (values as JSON, a key one record lacks as
        null), in the stored record's key order; empty when the records agree.
    """
    keys = list(stored) + [key for key in given if key not in stored]
    return ", ".join(
        f"{key} {_json(stored.get(key))} (now {_json(given.get(key))})"
        for key in keys if stored.get(key) != given.get(key))


def _json(value: object) -> str:
    return json.dumps(value, ensure_ascii=False)


def check_stiffness(stiffness: float | None) -> None:
    """Raise a ``ValueError`` unless ``stiffness`` is ``None`` (the hand's own) or in
    ``(0, MAX_STIFFNESS]`` N·m/rad."""
    if stiffness is not None and not 0.0 < stiffness <= MAX_STIFFNESS:
        raise ValueError(f"stiffness must be a number above 0 and at most {MAX_STIFFNESS:g} "
                         f"N·m/rad, got {stiffness}")


def default_weights(strategy: str) -> tuple[float, ...]:
    """The Q_m weights of ``strategy`` when none are given: the paper's ``w2 = 1`` for its
    plain BO, the weights learned from lifts for graspbo's searches."""
    chosen = QualityWeights() if strategy == "paper" else LIFT_WEIGHTS
    return chosen.as_tuple()


def _choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
