"""The paper's experiments as campaign presets: which optimizations each one runs.

A campaign is a grid of *cells* (object, mode, evaluation function, Q_m weights, world,
search strategy), each optimized ``reps`` times with its own seed. After an optimization some
cells test its answer: ``lift_real`` lifts it in the perturbed "real" world (see
:mod:`graspbo.sim.perturbed`), and ``lift_trials`` lifts there the run's trials whose fingertips
touched the object, in order, until one holds.

The cells reproduce the paper with its plain BO (``strategy="paper"``: an infeasible pose costs
a trial, the answer is the best trial). Tables IV and V also have a *robust* twin of each cell:
graspbo's default search (no trial on a pose the cheap check rejects, the surface prior) whose
answer is chosen by the robustness check (the best distinct grasps lifted under perturbations,
see :mod:`graspbo.optimize.robustness`), run on the same seeds as the paper's cell.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

#: The metric names of Q_m's weights, in weight order (w1..w4).
METRICS = ("iso", "eps", "vol", "uni")
#: Label of each metric's single-weight setting, as in the paper's table headers.
METRIC_LABELS = {"iso": "w1 = 1", "eps": "w2 = 1", "vol": "w3 = 1", "uni": "w4 = 1"}

Weights = tuple[float, float, float, float]
W2 = (0.0, 1.0, 0.0, 0.0)


def single(metric: str) -> Weights:
    """Weights with all of Q_m on ``metric``."""
    weights = [0.0, 0.0, 0.0, 0.0]
    weights[METRICS.index(metric)] = 1.0
    return (weights[0], weights[1], weights[2], weights[3])


def metric_of(weights: Weights) -> str | None:
    """The metric carrying all of the weight, or ``None`` for a mixture."""
    for metric, weight in zip(METRICS, weights, strict=True):
        if weight == 1.0:
            return metric
    return None


@dataclass(frozen=True)
class Cell:
    """One configuration a campaign optimizes ``reps`` times.

    Parameters
    ----------
    object : str
        Catalogue name of the object.
    mode : {"free", "arm"}
        Free-floating hand or hand on the arm.
    objective : {"simple", "cp", "ar", "gr"}
        Evaluation function.
    weights : tuple of 4 floats
        Q_m weights.
    label : str
        Column label of the cell in its table.
    world : {"ideal", "perturbed"}
        Where the optimization runs.
    lift_real : int
        Lift attempts of the optimum in the perturbed world after the optimization.
    lift_trials : bool
        Lift the run's touching trials in the perturbed world until one holds.
    strategy : {"paper", "graspbo", "robust"}
        The search (see :class:`graspbo.optimize.OptimizeConfig`); other than ``"paper"``,
        the answer is the one the robustness check chooses.
    contact_count : {"taxels", "contacts"} or None
        What n_c of the Contact Reward counts (None: the default, active taxels).
    """

    object: str
    mode: str
    objective: str
    weights: Weights
    label: str
    world: str = "ideal"
    lift_real: int = 0
    lift_trials: bool = False
    strategy: str = "paper"
    contact_count: str | None = None

    @property
    def sensing(self) -> str:
        """Contacts from the simulator (ideal world) or from the taxels (perturbed world)."""
        return "tactile" if self.world == "perturbed" else "ideal"

    @property
    def seed_key(self) -> str:
        """What the cell's seeds derive from: its settings without the strategy, so a robust
        twin runs on the paper cell's seeds."""
        weights = ",".join(f"{w:g}" for w in self.weights)
        count = "" if self.contact_count is None else f"-nc-{self.contact_count}"
        return f"{self.object}/{self.objective}-{self.mode}-{self.world}-w{weights}{count}"

    @property
    def key(self) -> str:
        """Stable identifier of the cell, also part of its runs' names."""
        return self.seed_key if self.strategy == "paper" else f"{self.seed_key}-{self.strategy}"

    @property
    def robust(self) -> bool:
        """Whether the robustness check chooses the answer (every strategy but the paper's)."""
        return self.strategy != "paper"


@dataclass(frozen=True)
class Preset:
    """One of the paper's experiments.

    Parameters
    ----------
    name : str
        Name used on the command line.
    table : str
        The paper's table it reproduces.
    description : str
        One line on what it runs, naming no object (a campaign may run other objects: its
        report's heading names them).
    objects : tuple of str
        The paper's objects.
    reps, n_init, iterations : int
        The paper's budget: optimizations per cell, initial design, BO trials.
    build : callable
        ``build(objects, mode, weights) -> list[Cell]``; ``mode`` overrides every cell's mode
        when given, ``weights`` the Q_m weights of presets that take them.
    """

    name: str
    table: str
    description: str
    objects: tuple[str, ...]
    reps: int
    n_init: int
    iterations: int
    build: Callable[[tuple[str, ...], str | None, Weights | None], list[Cell]]

    def cells(self, objects: tuple[str, ...] | None = None, *, mode: str | None = None,
              weights: Weights | None = None) -> list[Cell]:
        """The cells for ``objects`` (default the paper's), duplicates removed, in order."""
        unique: dict[str, Cell] = {}
        for cell in self.build(tuple(objects or self.objects), mode, weights):
            unique.setdefault(cell.key, cell)
        return list(unique.values())


def _ablation(objects: tuple[str, ...], mode: str | None, _w: Weights | None) -> list[Cell]:
    variants = (("simple", "free", "y_simple FH"), ("simple", "arm", "y_simple FM"),
                ("cp", "arm", "Cas. FM"), ("ar", "arm", "y_AR FM"), ("gr", "arm", "y_gr FM"))
    # n_c of the Contact Reward: the paper's text allows counting contacts or active taxels
    # (the default); the ablation measures the other reading too
    return [Cell(obj, mode or m, objective, W2, label)
            for obj in objects for objective, m, label in variants] + [
        Cell(obj, mode or "arm", "gr", W2, "y_gr FM, n_c contacts", contact_count="contacts")
        for obj in objects]


def _objects(objects: tuple[str, ...], mode: str | None, _w: Weights | None) -> list[Cell]:
    return [Cell(obj, mode or "arm", "gr", W2, "y_gr w2 = 1") for obj in objects]


def _metrics(objects: tuple[str, ...], mode: str | None, _w: Weights | None) -> list[Cell]:
    return [Cell(obj, mode or "arm", "gr", single(m), METRIC_LABELS[m])
            for obj in objects for m in METRICS]


#: The strategy of the robust twin cells of Tables IV and V: the default of ``graspbo optimize``.
ROBUST_STRATEGY = "graspbo"


def _transfer(objects: tuple[str, ...], mode: str | None, _w: Weights | None) -> list[Cell]:
    return [Cell(obj, mode or "arm", "gr", single(m), METRIC_LABELS[m], lift_real=1,
                 strategy=strategy)
            for strategy in ("paper", ROBUST_STRATEGY) for obj in objects for m in METRICS]


#: Q_m weights of the ``real`` preset when no transfer campaign is given: the paper's shares
#: of transfer successes (Table IV totals 8, 9, 5, 9 of 31).
PAPER_REAL_WEIGHTS: Weights = (8 / 31, 9 / 31, 5 / 31, 9 / 31)


def _real(objects: tuple[str, ...], mode: str | None, weights: Weights | None) -> list[Cell]:
    chosen = weights or PAPER_REAL_WEIGHTS
    return [Cell(obj, mode or "arm", "gr", chosen, "y_gr, Q_m from transfer", world="perturbed",
                 lift_real=1, lift_trials=True, strategy=strategy)
            for strategy in ("paper", ROBUST_STRATEGY) for obj in objects]


PRESETS: dict[str, Preset] = {
    preset.name: preset
    for preset in (
        Preset("ablation", "Table I",
               "w2 = 1: y_simple free hand and arm, CP, y_AR, y_gr on the arm",
               ("mustard_bottle",), 10, 20, 50, _ablation),
        Preset("objects", "Table II", "y_gr with w2 = 1 on the arm",
               ("mustard_bottle", "ycb_mug", "power_drill"), 10, 20, 50, _objects),
        Preset("metrics", "Table III",
               "y_gr on the arm with each metric alone: time until y_gr > 0.5",
               ("mustard_bottle", "ycb_mug", "power_drill"), 10, 20, 50, _metrics),
        Preset("transfer", "Table IV",
               "optimize in the ideal simulation per metric, lift the optimum in the perturbed "
               "world", ("chips_can", "ycb_mug", "lego_duplo"), 5, 20, 50, _transfer),
        Preset("real", "Table V",
               "optimize in the perturbed world with Q_m weighted by the transfer successes",
               ("chips_can", "ycb_mug"), 5, 5, 25, _real),
    )
}


def get_preset(name: str) -> Preset:
    """The preset ``name``; ``ValueError`` listing the presets otherwise."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(
            f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}"
        ) from None
