"""A simulated world as data: the object and where it stands, the robot, the engine, the sensing
and the sim-to-real perturbation.

A :class:`WorldSpec` is frozen and round-trips through JSON (:meth:`WorldSpec.as_dict`,
:meth:`WorldSpec.from_dict`); every run stores its own with its config, a worker process is
handed one (never a half-built world), and :func:`graspbo.world.build_world` is the one way to
turn it into an executor. Pure data: nothing here imports a simulator.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

from graspbo.choices import MODES, SENSING, Mode, SensingKind
from graspbo.outcome import RestPose
from graspbo.robots.catalogue import DEFAULT_ROBOT, describe_robot, robot_key
from graspbo.world.perturbation import PerturbationSpec

#: The physics engines a world can be built in.
Engine = Literal["pybullet", "mujoco"]
ENGINES: tuple[Engine, ...] = ("pybullet", "mujoco")
#: How each engine is called in reports.
ENGINE_NAMES: dict[str, str] = {"pybullet": "PyBullet", "mujoco": "MuJoCo"}


@dataclass(frozen=True)
class ObjectSpec:
    """The object of a world and where it is put on the table.

    Parameters
    ----------
    source : str
        Catalogue name or path of a URDF or mesh file.
    scale : float
        Uniform scale of the object (0.001: a mesh in millimetres), default 1.
    placement : (x, y, yaw)
        Its bounding box centred at world (x, y) metres, turned by yaw radians, before it
        settles; default (0, 0, 0).
    ycb_dir : str or None
        Directory of the YCB models (``None``: ``GRASPBO_YCB_DIR``, the fetched ones, or the
        built-in approximations).
    rest : RestPose or None
        Where the object rests, given instead of ``placement``: the object starts in this
        orientation with its centre of mass above this (x, y) and its lowest point on the table
        top, then settles. The other engine's world of a run starts where the run's object
        came to rest, so both engines grasp the object in the same pose (an object at rest on
        a curved side can topple one way in one engine and stay in the other). ``None``: placed
        by ``placement`` and settled.
    """

    source: str
    scale: float = 1.0
    placement: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ycb_dir: str | None = None
    rest: RestPose | None = None

    def __post_init__(self) -> None:
        if not self.source:
            raise ValueError("object must be a catalogue name or a file path")
        if not (math.isfinite(self.scale) and self.scale > 0.0):
            raise ValueError(f"scale must be finite and positive, got {self.scale}")
        placement = tuple(float(v) for v in self.placement)
        if len(placement) != 3 or not all(math.isfinite(v) for v in placement):
            raise ValueError(f"object pose must be three finite numbers x,y,yaw; got "
                             f"{self.placement}")
        object.__setattr__(self, "placement", placement)
        if self.rest is not None:
            object.__setattr__(self, "rest", _rest_pose(self.rest))


def _rest_pose(values: Sequence[float]) -> RestPose:
    """``values`` as a :data:`RestPose`, its quaternion normalized.

    Raises
    ------
    ValueError
        Not seven finite numbers, or a zero quaternion.
    """
    numbers = tuple(float(v) for v in values)
    if len(numbers) != 7 or not all(math.isfinite(v) for v in numbers):
        raise ValueError(f"a rest pose is seven finite numbers x,y,z,qx,qy,qz,qw; got {values}")
    norm = math.sqrt(sum(v * v for v in numbers[3:]))
    if norm < 1e-9:
        raise ValueError(f"a rest pose's quaternion must not be zero; got {values}")
    if abs(norm - 1.0) < 1e-12:  # a unit quaternion kept as it is: round trips are exact
        norm = 1.0
    x, y, z = numbers[:3]
    qx, qy, qz, qw = (v / norm for v in numbers[3:])
    return (x, y, z, qx, qy, qz, qw)


@dataclass(frozen=True)
class RobotSpec:
    """The robot of a world: a described robot's hand, free-floating or on its arm.

    Parameters
    ----------
    name : str
        A built-in robot (:func:`graspbo.robots.builtin_robots`: ``"clash"``, the paper's
        CLASH on the KUKA iiwa, ``"panda"``...) or the path of a robot description file
        (:mod:`graspbo.robots.description`), kept as its absolute path (so equal robots give
        equal world keys from any directory).
    mount : {"free", "arm"}
        Free-floating hand, or the hand on the robot's arm beside the workbench.

    Raises
    ------
    ValueError
        The robot is unknown or its description invalid
        (:class:`~graspbo.robots.RobotDescriptionError`), or it has no arm for ``"arm"``.
    """

    name: str = DEFAULT_ROBOT
    mount: Mode = "free"

    def __post_init__(self) -> None:
        if self.mount not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}; got {self.mount!r}")
        object.__setattr__(self, "name", robot_key(self.name))  # a file by its absolute path
        description = describe_robot(self.name)
        if self.mount == "arm" and description.arm is None:
            raise ValueError(f"robot {self.name!r} has no arm: it runs free-floating only "
                             "(mode free)")


@dataclass(frozen=True)
class WorldSpec:
    """Everything that makes a simulated world.

    Parameters
    ----------
    object : ObjectSpec
        The object and its placement.
    robot : RobotSpec
        The hand and its mount.
    engine : {"pybullet", "mujoco"}
        The physics engine.
    sensing : {"ideal", "tactile"}
        Contacts as the simulator has them, or rebuilt from the taxels.
    taxel_noise : float or None
        Gaussian noise per taxel axis, newtons; ``None``: the tactile model's default.
    perturbation : PerturbationSpec or None
        The sim-to-real gap the world is seen through (:mod:`graspbo.sim.perturbed`), or none.
    seed : int
        Seed of the world's own randomness (taxel noise; the perturbation's draws).
    """

    object: ObjectSpec
    robot: RobotSpec = RobotSpec()
    engine: Engine = "pybullet"
    sensing: SensingKind = "ideal"
    taxel_noise: float | None = None
    perturbation: PerturbationSpec | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.engine not in ENGINES:
            raise ValueError(f"engine must be one of {', '.join(ENGINES)}; got {self.engine!r}")
        if self.sensing not in SENSING:
            raise ValueError(f"sensing must be one of {', '.join(SENSING)}; got "
                             f"{self.sensing!r}")
        if self.taxel_noise is not None and not (math.isfinite(self.taxel_noise)
                                                 and self.taxel_noise >= 0.0):
            raise ValueError(f"taxel noise must be finite and >= 0, got {self.taxel_noise}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"world seed must be an integer >= 0, got {self.seed!r}")

    def perturbed(self, perturbation: PerturbationSpec) -> WorldSpec:
        """This world seen through ``perturbation``."""
        return replace(self, perturbation=perturbation)

    def reseeded(self, seed: int) -> WorldSpec:
        """This world with its own randomness seeded by ``seed``."""
        return replace(self, seed=seed)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (inverse: :meth:`from_dict`)."""
        obj: dict[str, Any] = {"source": self.object.source, "scale": self.object.scale,
                               "placement": list(self.object.placement),
                               "ycb_dir": self.object.ycb_dir}
        if self.object.rest is not None:  # only when given: a placed world's key is unchanged
            obj["rest"] = list(self.object.rest)
        return {
            "object": obj,
            "robot": {"name": self.robot.name, "mount": self.robot.mount},
            "engine": self.engine,
            "sensing": self.sensing,
            "taxel_noise": self.taxel_noise,
            "perturbation": None if self.perturbation is None else self.perturbation.as_dict(),
            "seed": self.seed,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> WorldSpec:
        """Rebuild from :meth:`as_dict`.

        Raises
        ------
        ValueError
            A field is missing or invalid.
        """
        try:
            obj = data["object"]
            perturbation = data.get("perturbation")
            return cls(
                object=ObjectSpec(source=obj["source"], scale=float(obj.get("scale", 1.0)),
                                  placement=tuple(obj.get("placement", (0.0, 0.0, 0.0))),
                                  ycb_dir=obj.get("ycb_dir"),
                                  rest=(None if obj.get("rest") is None
                                        else _rest_pose(obj["rest"]))),
                robot=_robot(data.get("robot", {})),
                engine=data.get("engine", "pybullet"),
                sensing=data.get("sensing", "ideal"),
                taxel_noise=data.get("taxel_noise"),
                perturbation=(None if perturbation is None
                              else PerturbationSpec.from_dict(perturbation)),
                seed=int(data.get("seed", 0)),
            )
        except (KeyError, TypeError) as error:
            raise ValueError(f"not a world spec: {error}") from None

    @property
    def key(self) -> str:
        """The world's identity as one string (equal specs, equal keys)."""
        return json.dumps(self.as_dict(), sort_keys=True)


def _robot(data: dict[str, Any]) -> RobotSpec:
    """A stored robot (before robots were data, ``{"hand": "clash", ...}``)."""
    name = data.get("name", data.get("hand", DEFAULT_ROBOT))
    return RobotSpec(name=name, mount=data.get("mount", "free"))


__all__ = [
    "ENGINES", "ENGINE_NAMES", "Engine", "ObjectSpec", "RestPose", "RobotSpec", "WorldSpec",
]
