"""The robots graspbo knows by name, and how a name or a file becomes a description."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from graspbo.robots.description import RobotDescription, load_description
from graspbo.robots.urdf_tree import RobotDescriptionError

#: Where the built-in descriptions live.
BUILTIN_DIR = Path(__file__).parent / "builtin"
#: The robot of a world that names none: the paper's CLASH (on the KUKA iiwa in arm mode).
DEFAULT_ROBOT = "clash"


def builtin_robots() -> tuple[str, ...]:
    """Names of the built-in robots, sorted."""
    return tuple(sorted(path.stem for path in BUILTIN_DIR.glob("*.toml")))


def robot_source(robot: str) -> Path:
    """The description file of ``robot``: a built-in name, or a path to a ``.toml`` file.

    Raises
    ------
    RobotDescriptionError
        Neither a built-in name nor an existing file (one line, naming the built-ins).
    """
    builtin = BUILTIN_DIR / f"{robot}.toml"
    if "/" not in robot and builtin.is_file():
        return builtin
    path = Path(robot).expanduser()
    if path.is_file():
        return path.resolve()
    raise RobotDescriptionError(f"robot {robot!r} is neither a built-in robot "
                                f"({', '.join(builtin_robots())}) nor a description file")


def robot_key(robot: str) -> str:
    """How a run stores ``robot``: a built-in's name, or its description file's absolute path
    (so the run resumes, and its world is rebuilt, from any directory).

    Raises
    ------
    RobotDescriptionError
        See :func:`robot_source`.
    """
    path = robot_source(robot)
    return path.stem if path.parent == BUILTIN_DIR else str(path)


@lru_cache(maxsize=32)
def _load(path: Path, stamp: float) -> RobotDescription:
    return load_description(path)


def describe_robot(robot: str) -> RobotDescription:
    """The validated description of ``robot`` (a built-in name or a TOML path), read once per
    file version.

    Raises
    ------
    RobotDescriptionError
        See :func:`robot_source` and :func:`graspbo.robots.description.load_description`.
    """
    path = robot_source(robot)
    return _load(path, path.stat().st_mtime)


__all__ = ["BUILTIN_DIR", "DEFAULT_ROBOT", "builtin_robots", "describe_robot", "robot_key",
           "robot_source"]
