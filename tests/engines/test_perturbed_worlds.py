"""The perturbed world in both engines: the same draws, exact identity without errors, and a
slipperier object dropped more often (one test body, two engines)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.outcome import GraspPose
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.world import ObjectSpec, PerturbationSpec, WorldSpec, build_world

ENGINES = ("pybullet", "mujoco")


def _world(path: Path, engine: str, perturbation: PerturbationSpec | None,
           seed: int = 7) -> WorldSpec:
    return WorldSpec(ObjectSpec(str(path)), engine=engine, sensing="tactile",  # type: ignore[arg-type]
                     taxel_noise=0.0 if perturbation is None else perturbation.taxel_noise,
                     perturbation=perturbation, seed=seed)


def _perturbed(spec: WorldSpec) -> PerturbedExecutor:
    world = build_world(spec)
    assert isinstance(world, PerturbedExecutor)
    return world


@pytest.fixture(scope="module")
def worlds(objects: dict[str, Path]) -> Iterator[dict[str, PerturbedExecutor]]:
    """The box's default perturbed world in each engine, same seed."""
    built = {engine: _perturbed(_world(objects["box"], engine, PerturbationSpec()))
             for engine in ENGINES}
    yield built
    for world in built.values():
        world.close()


def _top(world: PerturbedExecutor, **kwargs: float) -> GraspPose:
    return top_grasp_pose(world.base, **kwargs)  # type: ignore[arg-type]


def test_both_engines_draw_the_same_perturbations(
        worlds: dict[str, PerturbedExecutor]) -> None:
    bullet, mujoco = worlds["pybullet"], worlds["mujoco"]
    assert mujoco.nominal_friction == bullet.nominal_friction == 0.5
    pose = _top(bullet, roll=0.4)
    for attempt in (0, 1, 6):
        a, b = bullet.draw(pose, attempt), mujoco.draw(pose, attempt)
        np.testing.assert_array_equal(a.offset, b.offset)
        np.testing.assert_array_equal(a.joint_error, b.joint_error)
        assert (a.yaw, a.friction, a.stiffness_factor) == (b.yaw, b.friction, b.stiffness_factor)


def test_mujocos_friction_is_set_on_every_contact_of_the_object(
        worlds: dict[str, PerturbedExecutor]) -> None:
    """Set as PyBullet's changeDynamics does: the product with the hand's and the table's."""
    from graspbo.engines.mujoco.scene import MujocoScene

    scene = worlds["mujoco"].base.scene
    assert isinstance(scene, MujocoScene)
    scene.set_friction(0.2)
    try:
        scene.restore()
        table = [c.friction[0] for c in scene.data.contact[:scene.data.ncon]]
        assert table and np.allclose(table, 0.2 * scene.table_spec.lateral_friction)
        geoms = sorted(scene.object_geoms)
        np.testing.assert_allclose(scene.model.geom_friction[geoms, 0],
                                   0.2 * scene.hand_spec.lateral_friction)
        assert scene.friction == 0.2
    finally:
        scene.set_friction(scene.nominal_friction)


@pytest.mark.parametrize("engine", ENGINES)
def test_no_perturbation_is_exactly_the_unperturbed_world(
        objects: dict[str, Path], engine: str) -> None:
    plain = build_world(_world(objects["box"], engine, None))
    exact = _perturbed(_world(objects["box"], engine, PerturbationSpec.none()))
    try:
        pose = top_grasp_pose(plain, roll=0.3)  # type: ignore[arg-type]
        expected, measured = plain.execute(pose, lift=True), exact.execute(pose, lift=True,
                                                                           attempt=2)
    finally:
        plain.close()
        exact.close()
    np.testing.assert_array_equal(measured.joint_angles, expected.joint_angles)
    assert len(measured.tactile_contacts) == len(expected.tactile_contacts) == 3
    for a, b in zip(measured.tactile_contacts, expected.tactile_contacts, strict=True):
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_allclose(a.normal, b.normal, atol=1e-12)
        assert a.force == b.force
    assert measured.lift == expected.lift


@pytest.mark.parametrize("engine", ENGINES)
def test_half_the_friction_drops_a_marginal_grasp_more_often(
        objects: dict[str, Path], engine: str) -> None:
    """The 800 g box held by a centred top grasp, ten perturbed placements each: at its
    nominal friction every lift holds, at half of it some slide out of the fingers."""
    held = {}
    for scale in (1.0, 0.5):
        spec = _world(objects["heavy_box"], engine,
                      PerturbationSpec(friction_scale=(scale, scale)), seed=1)
        with _perturbed(spec) as world:
            pose = _top(world)
            held[scale] = sum(world.lift(pose, attempt=a).success for a in range(10))
    assert held[1.0] == 10 and held[0.5] < held[1.0], held
