"""The one factory of simulated worlds: a :class:`~graspbo.world.WorldSpec` in, an executor out.

Everything that needs a simulated world (an optimization, a campaign's worlds, the robustness
check's lift workers, the dashboard's pictures, the service's object checks, the benchmarks)
builds it here from a spec, so a world is fully described by its spec and a worker process
given the spec builds the world the caller has. The engine is imported only when a world of
it is built.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from graspbo.executor import Executor
from graspbo.world.perturbation import PerturbationSpec
from graspbo.world.spec import WorldSpec

if TYPE_CHECKING:
    from graspbo.sim.perturbable import PerturbableExecutor
    from graspbo.sim.perturbed import PerturbedExecutor


def build_world(spec: WorldSpec) -> Executor:
    """A new executor of the world ``spec`` (close it when done: it holds a physics client).

    The scene is the object of ``spec.object`` placed and settled on the table, with the hand
    free or on the arm (``spec.robot.mount``), sensing ``spec.sensing`` (taxel noise
    ``spec.taxel_noise`` when given), seeded by ``spec.seed``; with a ``spec.perturbation`` it is
    wrapped in :class:`graspbo.sim.perturbed.PerturbedExecutor`, seeded by ``spec.seed`` too.

    With ``spec.engine == "mujoco"`` the same fields build a
    :class:`graspbo.engines.mujoco.executor.MujocoExecutor` (the hand free or on the arm),
    wrapped the same way with a perturbation.

    Raises
    ------
    graspbo.sim.objects.ObjectNotFoundError, graspbo.sim.objects.ObjectPlacementError
        The object cannot be found, loaded or placed.
    """
    executor = _mujoco_world(spec) if spec.engine == "mujoco" else _pybullet_world(spec)
    if spec.perturbation is None:
        return executor
    try:
        return perturbed_view(executor, spec.perturbation, seed=spec.seed)
    except Exception:
        executor.close()
        raise


def _pybullet_world(spec: WorldSpec) -> PerturbableExecutor:
    """The PyBullet executor of ``spec``, unperturbed: the robot's hand (generated, or read
    from its description) free or on its arm."""
    from graspbo.robots import describe_robot
    from graspbo.sim.executor import SimExecutor
    from graspbo.sim.mounts import ArmMount, FreeMount, Mount
    from graspbo.sim.robot_parts import robot_arm, robot_hand
    from graspbo.sim.tactile import TactileSpec

    x, y, yaw = spec.object.placement
    tactile = None if spec.taxel_noise is None else TactileSpec(noise_std=spec.taxel_noise)
    description = describe_robot(spec.robot.name)
    mount: Mount = (ArmMount(robot_arm(description)) if spec.robot.mount == "arm"
                    else FreeMount())
    return SimExecutor.build(spec.object.source, mount, hand=robot_hand(description),
                             sensing=spec.sensing, tactile=tactile, ycb_dir=spec.object.ycb_dir,
                             seed=spec.seed, scale=spec.object.scale, object_xy=(x, y),
                             object_yaw=yaw, object_rest=spec.object.rest)


def _mujoco_world(spec: WorldSpec) -> PerturbableExecutor:
    """The MuJoCo executor of ``spec`` (the hand free or on the arm), unperturbed."""
    from graspbo.engines.mujoco.executor import MujocoExecutor
    from graspbo.robots import describe_robot
    from graspbo.sim.robot_parts import robot_arm, robot_hand
    from graspbo.sim.tactile import TactileSpec

    x, y, yaw = spec.object.placement
    tactile = None if spec.taxel_noise is None else TactileSpec(noise_std=spec.taxel_noise)
    description = describe_robot(spec.robot.name)
    return MujocoExecutor.build(spec.object.source, spec.robot.mount,
                                hand=robot_hand(description),
                                arm=robot_arm(description) if spec.robot.mount == "arm" else None,
                                sensing=spec.sensing, tactile=tactile,
                                ycb_dir=spec.object.ycb_dir, seed=spec.seed,
                                scale=spec.object.scale, object_xy=(x, y), object_yaw=yaw,
                                object_rest=spec.object.rest)


def perturbed_view(executor: PerturbableExecutor, perturbation: PerturbationSpec, *,
                   seed: int) -> PerturbedExecutor:
    """The world of ``executor`` seen through ``perturbation`` (draws seeded by ``seed``),
    sharing its scene: what :func:`build_world` gives for the perturbed spec of the world
    ``executor`` was built from, without building it again (closing the view closes
    ``executor``)."""
    from graspbo.sim.perturbed import PerturbedExecutor

    return PerturbedExecutor(executor, perturbation, seed=seed)


__all__ = ["build_world", "perturbed_view"]
