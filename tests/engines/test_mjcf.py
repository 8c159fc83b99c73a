"""The MJCF hand against its spec: joint ranges, the closure coupling, the pads, the friction
rule, measured by driving the model."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.engines.mujoco.mjcf import MujocoPhysics
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.tactile import TactileSpec

SPEC = HandSpec()


@pytest.fixture(scope="module")
def weightless(objects: dict[str, Path]) -> MujocoScene:
    """The box world without gravity: the joints show the drive alone."""
    executor = MujocoExecutor.build(objects["box"], physics=MujocoPhysics(gravity=0.0))
    scene = executor.scene
    scene.place_palm(np.array([0.3, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    return scene


def _hold(scene: MujocoScene, seconds: float) -> np.ndarray:
    for _ in range(scene.physics.steps(seconds)):
        scene.step()
    return scene.joint_angles()


def test_joints_and_links_are_named_and_ordered_as_the_spec(weightless: MujocoScene) -> None:
    model = weightless.model
    names = [model.joint(int(j)).name for j in range(model.njnt)
             if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
    assert tuple(names) == SPEC.joint_names
    np.testing.assert_allclose(model.jnt_range[[model.joint(n).id for n in names]],
                               np.column_stack([SPEC.lower_limits, SPEC.upper_limits]))


@pytest.mark.parametrize("closure", [0.0, 0.25, 0.5, 1.0])
def test_one_closure_command_drives_every_joint_by_the_spec_ratios(
        weightless: MujocoScene, closure: float) -> None:
    weightless.place_palm(np.array([0.3, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    weightless.data.ctrl[:] = closure
    expected = SPEC.preshape_angles + closure * (SPEC.target_angles - SPEC.preshape_angles)
    np.testing.assert_allclose(_hold(weightless, 1.0), expected, atol=1e-3)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_joints_stop_at_the_spec_ranges(weightless: MujocoScene, sign: float) -> None:
    weightless.place_palm(np.array([0.3, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    weightless.data.ctrl[:] = 1.0 if sign > 0 else 0.0
    weightless.data.qfrc_applied[weightless.joint_dofs] = sign * 1.5
    angles = _hold(weightless, 1.0)
    weightless.data.qfrc_applied[:] = 0.0
    limits = SPEC.upper_limits if sign > 0 else SPEC.lower_limits
    np.testing.assert_allclose(angles, limits, atol=0.02)


def test_a_blocked_joint_pushes_with_the_torque_limit(weightless: MujocoScene) -> None:
    """Far from its reference a joint's actuator saturates at the finger's torque limit, and
    the thumb's is twice a finger's (the spec's strength)."""
    weightless.place_palm(np.array([0.3, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    weightless.data.ctrl[:] = 1.0
    mujoco.mj_forward(weightless.model, weightless.data)
    np.testing.assert_allclose(weightless.data.actuator_force,
                               ClosingLaw(SPEC).torque_limit, rtol=1e-9)
    np.testing.assert_allclose(ClosingLaw(SPEC).torque_limit, [0.6] * 4 + [1.2] * 2)


def test_the_stiffness_is_the_spring_of_each_joint(weightless: MujocoScene) -> None:
    """A small torque on a joint held at its reference deflects it by torque / k."""
    weightless.place_palm(np.array([0.3, 0.0, 0.5]), np.array([0.0, 0.0, 0.0, 1.0]))
    weightless.data.ctrl[:] = 0.5
    rest = _hold(weightless, 0.5)
    weightless.data.qfrc_applied[weightless.joint_dofs] = 0.1
    deflection = _hold(weightless, 1.0) - rest
    weightless.data.qfrc_applied[:] = 0.0
    np.testing.assert_allclose(deflection, 0.1 / ClosingLaw(SPEC).k, rtol=0.02)


def test_taxel_sites_are_the_tactile_spec_grid(weightless: MujocoScene) -> None:
    model, data = weightless.model, weightless.data
    mujoco.mj_forward(model, data)
    centres = TactileSpec().taxel_centers(SPEC)
    body = weightless.link_bodies[SPEC.distal_links[0]]
    rotation = data.xmat[body].reshape(3, 3)
    site = data.site_xpos[model.site("finger0_distal_taxel_1_2").id]
    np.testing.assert_allclose(rotation.T @ (site - data.xpos[body]), centres[1, 2], atol=1e-9)
    assert model.nsite == SPEC.n_fingers * 16


def test_friction_is_the_product_of_the_bodies_coefficients(
        objects: dict[str, Path]) -> None:
    """Bullet multiplies the two coefficients: box 0.5 x pads 1.0, box 0.5 x table 1.0."""
    scene = MujocoExecutor.build(objects["box"], hand=SPEC.with_changes(lateral_friction=0.8)
                                 ).scene
    scene.restore()
    table = [c.friction[0] for c in scene.data.contact[:scene.data.ncon]]
    assert table and np.allclose(table, 0.5)
    assert scene.model.geom_friction[min(scene.object_geoms), 0] == pytest.approx(0.4)
