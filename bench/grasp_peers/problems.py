"""The benchmark's grasp problems: one executor per object, shared by every optimizer and seed."""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.choices import Mode
from graspbo.optimize import EvaluatedPoint, GraspProblem, OptimizeConfig

SOURCE_ROOT = Path(__file__).resolve().parents[2] / "src" / "graspbo"

#: The code that defines a grasp problem's values: hashed into the benchmarks' cache keys. The
#: MuJoCo engine, the world factory and the robot descriptions are part of it (a6bc703 moved
#: MuJoCo's drill and left this hash, then without them, unchanged).
PROBLEM_CODE = ("sim", "engines", "world", "robots", "objective", "grasp", "outcome.py")
#: The Q_m weights every benchmarked search is scored with: the paper's w2 = 1 (Q_eps alone),
#: given explicitly so no strategy's default weights enter the comparison.
BENCH_WEIGHTS = (0.0, 1.0, 0.0, 0.0)


def code_hash(parts: tuple[str, ...] = PROBLEM_CODE, root: Path = SOURCE_ROOT) -> str:
    """SHA-256 (hex, 12 digits) of the Python sources and robot descriptions (``.toml``) under
    ``root / part`` for each part."""
    digest = hashlib.sha256()
    for part in parts:
        path = root / part
        files = (sorted(file for file in path.rglob("*") if file.suffix in (".py", ".toml"))
                 if path.is_dir() else [path])
        for file in files:
            digest.update(str(file.relative_to(root)).encode())
            digest.update(file.read_bytes())
    return digest.hexdigest()[:12]


@dataclass
class BenchProblem:
    """A grasp problem of one object and mode, its build time and its identity."""

    object: str
    mode: str
    problem: GraspProblem
    build_seconds: float
    key: str

    @property
    def dim(self) -> int:
        """Dimension of the pose space."""
        return self.problem.pose_space.space.dim

    def evaluate_unit(self, u: np.ndarray) -> EvaluatedPoint:
        """Execute and score the point ``u`` of the unit cube."""
        return self.problem.evaluate(self.problem.pose_space.space.from_unit(u))

    def close(self) -> None:
        """Release the executor."""
        self.problem.close()


def open_problem(obj: str, mode: Mode, *, ycb_dir: str | None) -> BenchProblem:
    """Build the grasp problem of ``obj`` in ``mode``: y_gr with w2 = 1, ideal contact sensing.

    The key identifies the problem instance: the object, mode and objective, the pose space
    derived from the settled object, and a hash of the code that computes the values.
    """
    config = OptimizeConfig(object=obj, mode=mode, objective="gr", weights=BENCH_WEIGHTS,
                            ycb_dir=ycb_dir, lift_best=False)
    start = time.perf_counter()
    problem = GraspProblem(config)
    build = time.perf_counter() - start
    space = problem.pose_space.to_dict()
    identity = repr((obj, mode, "gr", config.weights, config.sensing,
                     [round(v, 9) for v in space["bounds_lower"] + space["bounds_upper"]],
                     code_hash()))
    key = hashlib.sha256(identity.encode()).hexdigest()[:12]
    return BenchProblem(obj, mode, problem, build, key)
