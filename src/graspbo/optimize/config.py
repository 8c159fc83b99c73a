"""The validated settings of one grasp optimization, stored with the run as JSON."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from graspbo.grasp import QualityWeights

Mode = Literal["free", "arm"]
ObjectiveKind = Literal["gr", "ar", "cp", "simple"]
OptimizerKind = Literal["bo", "random", "sobol"]
SpaceKind = Literal["pose", "pose+stiffness"]

MODES = ("free", "arm")
OBJECTIVES = ("gr", "ar", "cp", "simple")
OPTIMIZERS = ("bo", "random", "sobol")
SPACES = ("pose", "pose+stiffness")
HYPERPARAMETERS = ("mcmc", "map", "ml2")
SENSING = ("ideal", "tactile")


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
    weights : tuple of 4 floats
        Q_m weights (w1 iso, w2 eps, w3 vol, w4 uni), non-negative, summing to 1.
    n_init, iterations : int
        Initial-design size and number of optimizer-proposed trials after it.
    seed : int
        Seed of the optimizer (the initial design and every random choice it makes).
    sensing : {"ideal", "tactile"}
        Contacts scored from the simulator's ground truth or from the taxel readings.
    stiffness : float or None
        Finger joint stiffness, N·m/rad; ``None`` keeps the hand's default.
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
    """

    object: str = "mustard_bottle"
    mode: Mode = "arm"
    objective: ObjectiveKind = "gr"
    weights: tuple[float, float, float, float] = (0.0, 1.0, 0.0, 0.0)
    n_init: int = 20
    iterations: int = 50
    seed: int = 0
    sensing: Literal["ideal", "tactile"] = "ideal"
    stiffness: float | None = None
    space: SpaceKind = "pose"
    optimizer: OptimizerKind = "bo"
    hyperparameters: str = "mcmc"
    ycb_dir: str | None = None
    lift_best: bool = True
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        _choice("mode", self.mode, MODES)
        _choice("objective", self.objective, OBJECTIVES)
        _choice("optimizer", self.optimizer, OPTIMIZERS)
        _choice("space", self.space, SPACES)
        _choice("hyperparameters", self.hyperparameters, HYPERPARAMETERS)
        _choice("sensing", self.sensing, SENSING)
        if not self.object:
            raise ValueError("object must be a catalogue name or a file path")
        if isinstance(self.n_init, bool) or int(self.n_init) != self.n_init or self.n_init < 1:
            raise ValueError(f"init must be an integer >= 1, got {self.n_init}")
        if (
            isinstance(self.iterations, bool)
            or int(self.iterations) != self.iterations
            or self.iterations < 0
        ):
            raise ValueError(f"iterations must be an integer >= 0, got {self.iterations}")
        if self.stiffness is not None and not self.stiffness > 0:
            raise ValueError(f"stiffness must be positive, got {self.stiffness}")
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        if len(self.weights) != 4:
            raise ValueError(
                f"weights must have 4 entries (iso, eps, vol, uni), got {self.weights}"
            )
        QualityWeights(*self.weights)  # raises a ValueError naming what is wrong

    @property
    def n_trials(self) -> int:
        """Total number of trials of the run."""
        return self.n_init + self.iterations

    def to_json(self) -> str:
        """Serialize to a JSON string (stable key order)."""
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> OptimizeConfig:
        """Rebuild from :meth:`to_json`'s content."""
        data = dict(data)
        data["weights"] = tuple(data.get("weights", cls.weights))
        return cls(**data)

    def same_problem(self, other: OptimizeConfig) -> bool:
        """Whether ``other`` continues the same run (everything but the budget agrees)."""
        mine, theirs = asdict(self), asdict(other)
        for key in ("iterations", "lift_best"):
            mine.pop(key)
            theirs.pop(key)
        return mine == theirs


def _choice(name: str, value: object, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
