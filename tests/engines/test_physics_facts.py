"""The MuJoCo world against independent facts: a pressed sphere on a pad, a held and a
slipping box (the latter in both engines)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import graspbo.engines.mujoco.scene as scene_module
from graspbo.engines.mujoco.contacts import read_contact_points
from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.engines.mujoco.mjcf import OBJECT, MujocoPhysics, scene_mjcf
from graspbo.engines.mujoco.tactile import ideal_readings
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.hand.spec import HandSpec
from graspbo.world import ObjectSpec, WorldSpec, build_world

#: The press and the push on the sphere, newtons (inside its friction cone: mu 0.5 x 2 N).
PRESS, PUSH = 2.0, 0.4
#: Straight, stiff fingers: the pad tilts by under 0.02 rad under the press.
FLAT_HAND = HandSpec(preshape=(0.0, 0.0), stiffness=20.0, torque_limit=5.0)
#: The sphere is a probe that translates but never turns, as a rig holds an indenter: three
#: slide joints in place of its free joint. (Zeroing a free sphere's angular velocity every step
#: is no such probe: the friction then stops the contact point by spinning the light sphere,
#: the spin is thrown away, and the sphere slides 9 mm in 0.8 s under the press alone.)
PROBE_JOINTS = "".join(f'<joint name="{name}" type="slide" axis="{axis}"/>' for name, axis in (
    (OBJECT, "1 0 0"), (f"{OBJECT}_y", "0 1 0"), (f"{OBJECT}_z", "0 0 1")))


@dataclass(frozen=True)
class Pressed:
    """Pad readings (rows, cols, 3: shear across, shear along, normal) and loads on the pad
    (along it toward the tip, into it), pressed still and pushed."""

    still: np.ndarray
    pushed: np.ndarray
    still_load: np.ndarray
    pushed_load: np.ndarray
    moved: float


def _probe_mjcf(*args: Any, **kwargs: Any) -> str:
    return scene_mjcf(*args, **kwargs).replace(f'<freejoint name="{OBJECT}"/>', PROBE_JOINTS)


@pytest.fixture(scope="module")
def pressed(objects: dict[str, Path]) -> Pressed:
    """Taxel readings of finger 0's pad with the sphere pressed on taxel (1, 2), without and
    with a push toward the fingertip, the loads in the pad's frame at the end of each, and how
    far the pushed sphere moved along the pad in the last 0.2 s of the push, metres."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(scene_module, "scene_mjcf", _probe_mjcf)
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
    qpos = scene.model.joint(OBJECT).qposadr[0]
    data.qpos[qpos:qpos + 3] = taxel + 0.0101 * pad_up - scene.model.body_pos[scene.object_body]
    readings, loads, moved = [], [], 0.0
    tip = rotation[:, 2]  # the pad's length axis, toward the fingertip
    for push in (0.0, PUSH):
        data.xfrc_applied[scene.object_body, :3] = -PRESS * pad_up + push * tip
        samples = []
        for step in range(400):
            scene.step()
            if step == 299:
                start = float(scene.object_position() @ tip)
            if step >= 300:
                samples.append(read_contact_points(scene))
        moved = float(scene.object_position() @ tip) - start
        readings.append(ideal_readings(scene, executor.tactile, samples)[0])
        # the stiff finger still bends by about 0.013 rad: the pad's frame now
        now = data.xmat[body].reshape(3, 3)
        force = data.xfrc_applied[scene.object_body, :3]
        loads.append(np.array([force @ now[:, 2], force @ now[:, 0]]))
    return Pressed(readings[0], readings[1], loads[0], loads[1], moved)


def test_a_pressed_sphere_lights_the_taxel_under_it(pressed: Pressed) -> None:
    still = pressed.still
    assert np.unravel_index(np.argmax(still[..., 2]), still.shape[:2]) == (1, 2)


def test_the_taxels_read_the_press_as_normal_force(pressed: Pressed) -> None:
    assert pressed.still[..., 2].sum() == pytest.approx(pressed.still_load[1], rel=0.02)
    assert pressed.pushed[..., 2].sum() == pytest.approx(pressed.pushed_load[1], rel=0.02)
    assert pressed.still_load[1] == pytest.approx(PRESS, rel=0.01)


def test_the_shear_is_the_load_along_the_pad(pressed: Pressed) -> None:
    """Pressed alone, the shear is the press's component along the bent pad (0.025 N); pushed
    toward the tip, it grows by the push."""
    for readings, load in ((pressed.still, pressed.still_load),
                           (pressed.pushed, pressed.pushed_load)):
        across, along = readings[..., :2].sum(axis=(0, 1))
        assert along == pytest.approx(load[0], abs=0.005)
        assert abs(across) < 0.005
    assert pressed.pushed_load[0] - pressed.still_load[0] == pytest.approx(PUSH, rel=0.02)


def test_a_push_inside_the_friction_cone_does_not_slide_the_probe(pressed: Pressed) -> None:
    """Static friction: 0.4 N along the pad under a 2 N press (mu 0.5) holds the probe (MuJoCo's
    soft friction alone creeps 0.55 mm/s here; the noslip pass holds it)."""
    assert abs(pressed.moved) < 1e-5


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
    # squeezed out of the pinch while the hand closes (not_grasped), or in the lift
    assert not pinched.success and pinched.reason in ("not_grasped", "dropped", "touched_table",
                                                      "object_lost")
