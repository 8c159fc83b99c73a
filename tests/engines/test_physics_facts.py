"""The MuJoCo world against independent facts: a pressed sphere on a pad, a held and a
slipping box (the latter in both engines)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from graspbo.engines.mujoco.contacts import read_contact_points
from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.engines.mujoco.mjcf import MujocoPhysics
from graspbo.engines.mujoco.tactile import ideal_readings
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.hand.spec import HandSpec
from graspbo.world import ObjectSpec, WorldSpec, build_world

#: The press and the push on the sphere, newtons (inside its friction cone: mu 0.5 x 2 N).
PRESS, PUSH = 2.0, 0.4
#: Straight, stiff fingers: the pad tilts by under 0.01 rad under the press.
FLAT_HAND = HandSpec(preshape=(0.0, 0.0), stiffness=20.0, torque_limit=5.0)
#: The sphere is a probe that does not turn (its angular velocity is zeroed every step): what
#: is left of the pad's tilt would roll a free sphere away, while a probe that does not roll is
#: held by friction, as a fingertip holds a load.


#: Measured, MuJoCo 4.2.0: the pressed probe creeps toward the fingertip by about one taxel
#: (6 mm) in 0.8 s and a push of 0.4 N moves it off the pad, though both loads are well inside
#: the friction cone (mu 0.5): the pad contact's soft friction, an open problem of this world.
CREEP = pytest.mark.xfail(strict=True, reason="the probe creeps on the pad (open, issue 34)")


@pytest.fixture(scope="module")
def pressed(objects: dict[str, Path]) -> tuple[np.ndarray, np.ndarray]:
    """Taxel readings of finger 0's pad with the sphere pressed on taxel (1, 2), without and
    with a push toward the fingertip."""
    executor = MujocoExecutor.build(objects["sphere"], hand=FLAT_HAND,
                                    physics=MujocoPhysics(gravity=0.0))
    scene, data = executor.scene, executor.scene.data
    # Palm x along world -z: the straight fingers point along world +x, finger 0's pad up.
    scene.place_palm(np.array([0.0, 0.3, 0.5]), np.array([0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)]))
    body = scene.link_bodies[FLAT_HAND.distal_links[0]]
    rotation = data.xmat[body].reshape(3, 3)
    pad_up = -rotation[:, 0]
    assert pad_up == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)
    taxel = data.xpos[body] + rotation @ executor.tactile.centers[1, 2]
    qpos = scene.model.joint("object").qposadr[0]
    data.qpos[qpos:qpos + 3] = taxel + 0.0101 * pad_up
    data.qpos[qpos + 3:qpos + 7] = [1.0, 0.0, 0.0, 0.0]
    readings = []
    tip = rotation[:, 2]  # the pad's length axis, toward the fingertip
    for push in (0.0, PUSH):
        # the push acts at the contact point (a force at the centre would roll the sphere)
        data.xfrc_applied[scene.object_body, :3] = -PRESS * pad_up + push * tip
        data.xfrc_applied[scene.object_body, 3:] = np.cross(-0.01 * pad_up, push * tip)
        samples = []
        for step in range(400):
            data.qvel[scene.object_dof + 3:scene.object_dof + 6] = 0.0
            scene.step()
            if step >= 300:
                samples.append(read_contact_points(scene))
        readings.append(ideal_readings(scene, executor.tactile, samples)[0])
    return readings[0], readings[1]


@CREEP
def test_a_pressed_sphere_lights_the_taxel_under_it(
        pressed: tuple[np.ndarray, np.ndarray]) -> None:
    still, _ = pressed
    assert np.unravel_index(np.argmax(still[..., 2]), still.shape[:2]) == (1, 2)


@CREEP
def test_the_taxels_read_the_press_as_normal_force(
        pressed: tuple[np.ndarray, np.ndarray]) -> None:
    still, pushed = pressed
    assert still[..., 2].sum() == pytest.approx(PRESS, rel=0.02)
    assert pushed[..., 2].sum() == pytest.approx(PRESS, rel=0.02)
    assert abs(still[..., :2].sum(axis=(0, 1))).max() < 0.02


@CREEP
def test_a_push_toward_the_tip_reads_as_shear_toward_the_tip(
        pressed: tuple[np.ndarray, np.ndarray]) -> None:
    _, pushed = pressed
    shear_width, shear_length = pushed[..., :2].sum(axis=(0, 1))
    assert shear_length == pytest.approx(PUSH, rel=0.05)
    assert abs(shear_width) < 0.02


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_centred_grasp_holds_and_an_edge_pinch_under_low_friction_slips(
        objects: dict[str, Path], engine: str) -> None:
    world = build_world(WorldSpec(ObjectSpec(str(objects["slippery_box"])), engine=engine))
    try:
        held = world.lift(top_grasp_pose(world))  # type: ignore[arg-type]
        pinched = world.lift(top_grasp_pose(world, offset=(0.0, 0.03)))  # type: ignore[arg-type]
    finally:
        world.close()
    assert held.success and held.slip < 0.005, held
    assert not pinched.success and pinched.reason in ("dropped", "touched_table", "object_lost")
