"""The named choices of a run's settings, in a module that imports nothing heavy.

The command line types its options with these (so ``--help`` lists them and typer refuses any
other value) without importing NumPy; :class:`graspbo.optimize.OptimizeConfig`, the quality
weights and the evaluation functions use the same definitions.
"""

from __future__ import annotations

from typing import Literal

Mode = Literal["free", "arm"]
ObjectiveKind = Literal["gr", "ar", "cp", "simple"]
OptimizerKind = Literal["bo", "random", "sobol"]
SpaceKind = Literal["pose", "pose+stiffness"]
Strategy = Literal["graspbo", "robust", "paper"]
SensingKind = Literal["ideal", "tactile"]
ContactCount = Literal["taxels", "contacts"]
MetricName = Literal["iso", "eps", "vol", "uni"]
QualityTerm = Literal["iso", "eps", "vol", "uni", "sup", "res"]

#: The budget of a run when none is given: the paper's 20 initial and 50 proposed trials.
DEFAULT_N_INIT, DEFAULT_ITERATIONS = 20, 50

#: What the robustness check does with each candidate in the perturbed world: lift it, or
#: lift and carry it (the transport test).
CheckTest = Literal["lift", "transport"]
CHECK_TESTS: tuple[CheckTest, ...] = ("lift", "transport")

STRATEGIES: tuple[Strategy, ...] = ("graspbo", "robust", "paper")
#: The strategies that ask the executor's cheap check before proposing a pose (a trial is an
#: executed grasp); ``"paper"`` spends a trial, scored 0, on an infeasible one.
GATED_STRATEGIES: tuple[Strategy, ...] = ("graspbo", "robust")
MODES: tuple[Mode, ...] = ("free", "arm")
OBJECTIVES: tuple[ObjectiveKind, ...] = ("gr", "ar", "cp", "simple")
OPTIMIZERS: tuple[OptimizerKind, ...] = ("bo", "random", "sobol")
SPACES: tuple[SpaceKind, ...] = ("pose", "pose+stiffness")
SENSING: tuple[SensingKind, ...] = ("ideal", "tactile")
CONTACT_COUNTS: tuple[ContactCount, ...] = ("taxels", "contacts")
#: The paper's four metrics.
METRIC_NAMES: tuple[MetricName, ...] = ("iso", "eps", "vol", "uni")
#: The terms Q_m can weight: the paper's four, the gravity support ``sup`` and the transport
#: resistance ``res`` (:mod:`graspbo.grasp.metrics`), which the paper does not have (four
#: weights leave both at 0, five leave ``res`` at 0).
QUALITY_TERMS: tuple[QualityTerm, ...] = (*METRIC_NAMES, "sup", "res")
