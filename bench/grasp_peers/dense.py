"""The limit: a dense scrambled Sobol search of the pose space, cached in a run store.

The run's name carries the problem key (object, mode, pose space and a hash of the problem's
code), so a rerun continues or reuses the stored points instead of evaluating them again, and
a changed problem gets a new run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspbo.objective.frames import pose_to_dict
from graspbo.store import RunStore, TrialRecord
from peers import GraspboOptimizer

#: Seed of the dense Sobol sequence (the optimizers' seeds are 0..9: a different sequence).
DENSE_SEED = 12_345


@dataclass(frozen=True)
class DenseResult:
    """The dense search of one problem."""

    run_name: str
    x: np.ndarray
    u: np.ndarray
    y: np.ndarray
    seconds: np.ndarray
    feasible: np.ndarray
    reused: int

    @property
    def best_y(self) -> float:
        """The best value found: the reference ("limit") for the optimizers."""
        return float(self.y.max())

    @property
    def best_u(self) -> np.ndarray:
        """The unit-cube point of the best value."""
        return self.u[int(np.argmax(self.y))]


def dense_search(bench_problem, store: RunStore, n_points: int, *, log=print) -> DenseResult:
    """Evaluate ``n_points`` Sobol points of ``bench_problem`` (reusing stored ones).

    Parameters
    ----------
    bench_problem : BenchProblem
        The problem.
    store : RunStore
        The cache.
    n_points : int
        Size of the search.
    log : callable
        Progress messages.
    """
    space = bench_problem.problem.pose_space.space
    name = f"dense-{bench_problem.object}-{bench_problem.mode}-{bench_problem.key}"
    config = {"kind": "dense-sobol", "object": bench_problem.object, "mode": bench_problem.mode,
              "objective": "gr", "weights": [0.0, 1.0, 0.0, 0.0], "seed": DENSE_SEED,
              "pose_space": bench_problem.problem.pose_space.to_dict()}
    store.ensure_run(name, config, DENSE_SEED)
    stored = store.trials(name)
    sobol = GraspboOptimizer("sobol", space.dim, seed=DENSE_SEED)
    for trial in stored:
        sobol.tell(space.to_unit(np.array(trial.x)), trial.y)
    reused = len(stored)
    if reused < n_points:
        log(f"dense search {bench_problem.object}: {reused} stored, evaluating "
            f"{n_points - reused} more")
    for index in range(reused, n_points):
        u = sobol.ask()
        point = bench_problem.evaluate_unit(u)
        outcome = point.outcome
        record = store.append_trial(name, TrialRecord(
            index=index, phase="init", x=tuple(float(v) for v in space.from_unit(u)),
            y=point.evaluation.y, components=point.evaluation.as_dict(),
            pose=pose_to_dict(point.pose), failure=outcome.failure or outcome.infeasible_reason,
            timings={"simulation": point.seconds},
        ))
        stored.append(record)
        sobol.tell(u, point.evaluation.y)
        if (index + 1) % 512 == 0:
            log(f"  dense {bench_problem.object}: {index + 1}/{n_points}, "
                f"best {max(t.y for t in stored):.4f}")
    trials = stored[:n_points]
    return DenseResult(
        run_name=name,
        x=np.array([t.x for t in trials]),
        u=np.clip(space.to_unit(np.array([t.x for t in trials])), 0.0, 1.0),
        y=np.array([t.y for t in trials]),
        seconds=np.array([t.timings.get("simulation", np.nan) for t in trials]),
        feasible=np.array([t.components.get("Q_c", 0.0) > 0 for t in trials]),
        reused=min(reused, n_points),
    )


def repeat_check(bench_problem, dense: DenseResult, n_points: int = 5) -> list[tuple[float, ...]]:
    """Re-evaluate the ``n_points`` best dense points twice; rows ``(stored y, y1, y2)``.

    The stored parameters are evaluated as they are (not through the unit cube), so any
    difference comes from the simulation, not from round-off in the inputs.
    """
    order = np.argsort(-dense.y)[:n_points]
    rows = []
    for i in order:
        again = [bench_problem.problem.evaluate(dense.x[i]).evaluation.y for _ in range(2)]
        rows.append((float(dense.y[i]), *again))
    return rows
