"""Campaigns: plan a preset's optimizations, skip what the store has, run the rest anywhere.

A campaign named ``NAME`` lives in a run store as

- a run ``NAME`` of kind ``"campaign"`` holding its settings (preset, seed, budget, mode,
  perturbation, and the engine and robot where they are not the defaults), and no trials;
- one run ``NAME/<object>/<cell>/rNN`` per optimization (kind ``"optimize"``, its config's
  ``extra`` naming the campaign, cell and repetition), with its lift tests in
  ``.../lift-real`` and ``.../lift-touching`` (kind ``"lift"``, one trial per lift: y = 1 on
  success);
- one session of the run ``NAME`` per invocation that ran tasks (its wall time, machine,
  backend, code revision; :meth:`graspbo.store.RunStore.sessions`), which is not a trial.

Re-running a campaign skips its finished optimizations and resumes the partial ones from their
stored trials. Its budget is decided before any work: a campaign resumed with more repetitions
per cell (``reps``) than it has is refused unless ``extend_budget`` is given, which stores the
new number and runs the new repetitions; fewer repetitions, or other BO trials per optimization
(``iterations``: its optimizations' lift tests and checks are of the answers of that budget),
are refused even then. Seeds come from :mod:`graspbo.experiments.seeding`, so the results do
not depend on the backend or the number of workers.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Protocol, get_args

from graspbo.choices import ContactCount, Strategy
from graspbo.experiments.campaign_budget import BUDGET_KEYS, budget_refusal, stored_reps
from graspbo.experiments.presets import Cell, Weights, get_preset
from graspbo.experiments.provenance import code_revision, machine_description
from graspbo.experiments.seeding import optimization_seed, world_seed
from graspbo.experiments.tasks import (
    RunPayload,
    Task,
    TaskResult,
    read_payloads,
    run_task,
    write_payloads,
)
from graspbo.experiments.worlds import ideal_world, perturbed_world, world_record
from graspbo.optimize import OptimizeConfig
from graspbo.optimize.config import Mode, ObjectiveKind, settings_differences
from graspbo.outcome import Sensing
from graspbo.robots import DEFAULT_ROBOT
from graspbo.robots.catalogue import robot_key
from graspbo.store import RunStore, SessionRecord
from graspbo.validation import choice
from graspbo.world import ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec
from graspbo.world.spec import ENGINES, Engine

ResultCallback = Callable[[TaskResult, int, int], None]

_MODES: tuple[Mode, ...] = get_args(Mode)
_SENSING: tuple[Sensing, ...] = get_args(Sensing)
_OBJECTIVES: tuple[ObjectiveKind, ...] = get_args(ObjectiveKind)
_STRATEGIES: tuple[Strategy, ...] = get_args(Strategy)
_COUNTS: tuple[ContactCount, ...] = get_args(ContactCount)
#: n_c of the cells that do not say: the default of ``OptimizeConfig``.
DEFAULT_COUNT: ContactCount = OptimizeConfig.contact_count


class CampaignConflictError(ValueError):
    """The campaign name is taken by a campaign with other settings, or another budget."""


@dataclass(frozen=True)
class CampaignSpec:
    """Everything that determines a campaign's optimizations.

    Parameters
    ----------
    preset : str
        Name of the preset (see :data:`graspbo.experiments.presets.PRESETS`).
    name : str or None
        Campaign name; default :meth:`default_name`.
    seed : int
        Campaign seed, default 0.
    reps, n_init, iterations : int or None
        Budget overrides; ``None`` keeps the preset's.
    objects : tuple of str or None
        Objects override; ``None`` keeps the preset's.
    mode : str or None
        Mode of every cell (``"free"`` or ``"arm"``); ``None`` keeps the preset's.
    weights : tuple of 4 floats or None
        Q_m weights of presets that take them (``real``).
    perturbation : dict or None
        :class:`graspbo.sim.perturbed.PerturbationSpec` fields; ``None`` the defaults.
    ycb_dir : str or None
        Directory of the YCB models.
    engine : {"pybullet", "mujoco"}
        The physics engine of every world of the campaign, default PyBullet.
    robot : str
        The robot of every world of the campaign: a built-in name
        (:func:`graspbo.robots.builtin_robots`) or a robot description file; default the
        paper's CLASH (:data:`graspbo.robots.DEFAULT_ROBOT`). A file is kept by its absolute
        path (:func:`graspbo.robots.catalogue.robot_key`, as runs store it), so the campaign
        resumes from any directory.

    Raises
    ------
    ValueError
        A setting is invalid: among them an unknown robot, a robot without an arm for a cell
        in arm mode, or a described robot in an engine that does not build it.
    """

    preset: str
    name: str | None = None
    seed: int = 0
    reps: int | None = None
    n_init: int | None = None
    iterations: int | None = None
    objects: tuple[str, ...] | None = None
    mode: str | None = None
    weights: Weights | None = None
    perturbation: dict[str, Any] | None = None
    ycb_dir: str | None = None
    engine: Engine = "pybullet"
    robot: str = DEFAULT_ROBOT

    def __post_init__(self) -> None:
        get_preset(self.preset)
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed!r}")
        for label, value, low in (("reps", self.reps, 1), ("init", self.n_init, 1),
                                  ("iterations", self.iterations, 0)):
            if value is not None and (isinstance(value, bool) or int(value) != value
                                      or value < low):
                raise ValueError(f"{label} must be an integer >= {low}, got {value!r}")
        if self.engine not in ENGINES:
            raise ValueError(f"engine must be one of {', '.join(ENGINES)}; got {self.engine!r}")
        if self.mode is not None and self.mode not in ("free", "arm"):
            raise ValueError(f"mode must be 'free' or 'arm', got {self.mode!r}")
        if self.objects is not None and not self.objects:
            raise ValueError("objects must name at least one object")
        spec = PerturbationSpec.from_dict(self.perturbation or {})
        object.__setattr__(self, "perturbation", spec.as_dict())
        self._check_robot()

    def _check_robot(self) -> None:
        """Keep the robot as runs store it, and refuse, before any world is built, a robot no
        cell's world can have (the worlds check it again: :class:`graspbo.world.RobotSpec`,
        :class:`WorldSpec`)."""
        if not isinstance(self.robot, str) or not self.robot:
            raise ValueError(f"robot must be a built-in robot name or a description file, got "
                             f"{self.robot!r}")
        object.__setattr__(self, "robot", robot_key(self.robot))
        cells = get_preset(self.preset).cells(self.objects, mode=self.mode,
                                              weights=self.weights)
        for mode in sorted({choice("mode", cell.mode, _MODES) for cell in cells}):
            WorldSpec(ObjectSpec(cells[0].object), RobotSpec(name=self.robot, mount=mode),
                      engine=self.engine)

    @property
    def budget(self) -> tuple[int, int, int]:
        """``(reps, n_init, iterations)`` after the overrides."""
        preset = get_preset(self.preset)
        return (self.reps or preset.reps,
                preset.n_init if self.n_init is None else self.n_init,
                preset.iterations if self.iterations is None else self.iterations)

    def default_name(self) -> str:
        """The preset's name, with the budget when init or iterations are overridden, the mode
        when it is, the robot when it is not the CLASH (its file's stem for a description file)
        and the engine when it is not PyBullet."""
        preset = get_preset(self.preset)
        _reps, n_init, iterations = self.budget
        name = self.preset
        if (n_init, iterations) != (preset.n_init, preset.iterations):
            name += f"-{n_init}+{iterations}"
        if self.mode is not None:
            name += f"-{self.mode}"
        if self.robot != DEFAULT_ROBOT:
            name += f"-{Path(self.robot).stem}"
        if self.engine != "pybullet":
            name += f"-{self.engine}"
        return name

    @property
    def campaign_name(self) -> str:
        """The name in use."""
        return self.name or self.default_name()

    def record(self) -> dict[str, Any]:
        """The campaign run's config: what every optimization of it depends on, and its
        number of repetitions per cell."""
        reps, n_init, iterations = self.budget
        return {"kind": "campaign", "preset": self.preset, "seed": int(self.seed),
                "reps": reps, "n_init": n_init, "iterations": iterations, "mode": self.mode,
                "weights": None if self.weights is None else list(self.weights),
                "perturbation": self.perturbation, "ycb_dir": self.ycb_dir,
                # named only where it is not the default, so stored campaigns still resume
                **({} if self.engine == "pybullet" else {"engine": self.engine}),
                **({} if self.robot == DEFAULT_ROBOT else {"robot": self.robot})}


def plan(spec: CampaignSpec) -> list[Task]:
    """The campaign's tasks, cell by cell and repetition by repetition."""
    preset = get_preset(spec.preset)
    reps, n_init, iterations = spec.budget
    name = spec.campaign_name
    tasks = []
    for cell in preset.cells(spec.objects, mode=spec.mode, weights=spec.weights):
        for rep in range(reps):
            tasks.append(_task(spec, name, cell, rep, n_init, iterations))
    return tasks


def _task(spec: CampaignSpec, name: str, cell: Cell, rep: int, n_init: int,
          iterations: int) -> Task:
    seed = optimization_seed(spec.seed, cell.seed_key, rep)
    # A preset's cell holds plain strings; these are the config's Literal choices.
    mode = choice("mode", cell.mode, _MODES)
    sensing = choice("sensing", cell.sensing, _SENSING)
    objective = choice("objective", cell.objective, _OBJECTIVES)
    real = None
    if cell.world == "perturbed" or cell.lift_real or cell.lift_trials:
        real = perturbed_world(cell.object, mode,
                               PerturbationSpec.from_dict(spec.perturbation or {}),
                               spec.ycb_dir, world_seed(spec.seed, cell.object), spec.engine,
                               spec.robot)
    optimized_in = real if cell.world == "perturbed" else ideal_world(
        cell.object, mode, sensing, spec.ycb_dir, seed, spec.engine, spec.robot)
    assert optimized_in is not None
    run = f"{name}/{cell.key}/r{rep:02d}"
    config = OptimizeConfig(
        object=cell.object, mode=mode, objective=objective,
        weights=cell.weights, n_init=n_init, iterations=iterations, seed=seed,
        sensing=sensing, ycb_dir=spec.ycb_dir, lift_best=False, engine=spec.engine,
        robot=spec.robot,
        # The paper's cells use its plain BO, where an infeasible pose costs a trial and
        # scores 0; their robust twins the default search.
        strategy=choice("strategy", cell.strategy, _STRATEGIES),
        contact_count=choice("contact_count", cell.contact_count or DEFAULT_COUNT, _COUNTS),
        extra={"campaign": name, "preset": spec.preset, "cell": cell.key, "label": cell.label,
               "rep": rep, "world": world_record(optimized_in),
               "strategy": cell.strategy},
    )
    return Task(name, run, cell.key, cell.label, rep, config, optimized_in, real,
                cell.lift_real, cell.lift_trials, cell.robust)


def task_is_done(payloads: list[RunPayload], task: Task) -> bool:
    """Whether every run of ``task`` is stored and finished."""
    finished = {p.name for p in payloads if p.finished}
    return all(name in finished for name in task.run_names())


class Backend(Protocol):
    """Runs tasks and yields their results as they finish."""

    def run(self, tasks: list[tuple[Task, tuple[RunPayload, ...]]],
            store_path: Path) -> Iterator[TaskResult]: ...

    @property
    def description(self) -> str: ...


class SerialBackend:
    """Runs every task in this process, one after another."""

    description = "1 process"

    def run(self, tasks: list[tuple[Task, tuple[RunPayload, ...]]],
            store_path: Path) -> Iterator[TaskResult]:
        for task, _prefix in tasks:
            yield run_task(task, str(store_path))


@dataclass
class CampaignReport:
    """What one invocation of a campaign did."""

    name: str
    total: int
    skipped: int
    results: list[TaskResult] = field(default_factory=list)
    wall_time: float = 0.0
    code: str | None = None


def open_campaign(store: RunStore, spec: CampaignSpec, *, extend_budget: bool = False) -> str:
    """Create (or check) the campaign's run; return the campaign name.

    A campaign resumed with more repetitions per cell and ``extend_budget`` gets the new
    number stored in its record (and is running again until they are done).

    Raises
    ------
    CampaignConflictError
        A run of that name is not a campaign, or a campaign with other settings, or another
        budget that ``extend_budget`` does not allow (:func:`budget_refusal`). Nothing is
        changed then.
    """
    name = spec.campaign_name
    record = spec.record()
    run, _created = store.ensure_run(name, record, spec.seed)
    kind = run.config.get("kind")
    if kind != "campaign":
        raise CampaignConflictError(
            f"run {name!r} in {store.path} is of kind {kind!r}, not a campaign; give another "
            "--name")
    stored = dict(run.config)
    differences = settings_differences(
        {k: v for k, v in stored.items() if k not in BUDGET_KEYS},
        {k: v for k, v in record.items() if k not in BUDGET_KEYS})
    if differences:
        raise CampaignConflictError(
            f"campaign {name!r} in {store.path} was started with other settings: "
            f"{differences}; give another --name or the same settings"
        )
    reps = stored_reps(store, name, stored)
    stored["reps"] = record["reps"] if reps is None else reps
    refusal = budget_refusal(f"campaign {name!r} in {store.path}", stored, record,
                             extend=extend_budget)
    if refusal is not None:
        raise CampaignConflictError(refusal)
    if run.config.get("reps") != record["reps"]:
        store.update_run_config(name, {**run.config, "reps": record["reps"]},
                                reopen=stored["reps"] != record["reps"])
    return name


def run_campaign(
    spec: CampaignSpec,
    store_path: str | os.PathLike[str],
    *,
    backend: Backend | None = None,
    on_result: ResultCallback | None = None,
    on_plan: Callable[[int, int], None] | None = None,
    extend_budget: bool = False,
) -> CampaignReport:
    """Run the campaign ``spec`` into the store at ``store_path``.

    Finished tasks are skipped, partial ones resumed. Results are written into the store as the
    tasks finish (local workers write their trials directly, one by one).

    Parameters
    ----------
    spec : CampaignSpec
        The campaign.
    store_path : path
        The run store.
    backend : Backend or None
        Where tasks run; default :class:`SerialBackend`.
    on_result : callable or None
        Called with ``(result, n_done, n_total)`` after each finished task.
    on_plan : callable or None
        Called with ``(n_total, n_skipped)`` once the plan is known.
    extend_budget : bool
        Let a stored campaign of fewer repetitions per cell take ``spec``'s (stored before
        any task runs); without it another budget is refused (:func:`open_campaign`).
    """
    start = time.perf_counter()
    started = datetime.now(UTC).isoformat(timespec="seconds")
    store_path = Path(store_path)
    backend = backend or SerialBackend()
    tasks = plan(spec)
    with RunStore(store_path) as store:
        name = open_campaign(store, spec, extend_budget=extend_budget)
        pending = []
        for task in tasks:
            payloads = read_payloads(store, task.run_names())
            if not task_is_done(payloads, task):
                pending.append((task, tuple(payloads)))
    report = CampaignReport(name, len(tasks), len(tasks) - len(pending), code=code_revision())
    if on_plan is not None:
        on_plan(report.total, report.skipped)
    done = report.skipped
    with RunStore(store_path) as store:
        for result in backend.run(pending, store_path):
            write_payloads(store, result.runs)
            report.results.append(result)
            done += 1
            if on_result is not None:
                on_result(result, done, report.total)
        report.wall_time = time.perf_counter() - start
        if report.results:
            _record_session(store, spec, name, backend.description, started, report)
        if done == report.total:
            store.finish_run(name)
    return report


def _record_session(store: RunStore, spec: CampaignSpec, name: str, backend: str, started: str,
                    report: CampaignReport) -> None:
    reps, _n_init, _iterations = spec.budget
    store.add_session(name, SessionRecord(
        started=started, wall_time=report.wall_time, backend=backend,
        machine=machine_description(), code=report.code,
        details={"reps": reps, "objects": None if spec.objects is None else list(spec.objects),
                 "seed": int(spec.seed), "tasks_run": len(report.results),
                 "tasks_skipped": report.skipped,
                 "new_trials": sum(r.new_trials for r in report.results)},
    ))


def campaign_spec_from_record(record: dict[str, Any], **overrides: Any) -> CampaignSpec:
    """A :class:`CampaignSpec` from a stored campaign record (for reports and resumption)."""
    # The record is stored JSON; CampaignSpec's __post_init__ checks what it holds.
    keys = ("preset", "seed", "reps", "n_init", "iterations", "mode", "perturbation",
            "ycb_dir")
    values: dict[str, Any] = {k: record.get(k) for k in keys}
    weights = record.get("weights")
    values["weights"] = None if weights is None else tuple(weights)
    values["engine"] = record.get("engine", "pybullet")
    values["robot"] = record.get("robot", DEFAULT_ROBOT)
    values.update(overrides)
    return CampaignSpec(**values)

