"""The perturbed "real" world: seeded draws, exact identity without errors, measurement model."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from graspbo.experiments.worlds import perturbed_world
from graspbo.sim import SimExecutor, TactileSpec
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import PerturbationSpec, build_world

#: Only the joint errors: contacts move, the physics does not change.
JOINTS_ONLY = PerturbationSpec(taxel_noise=0.0, friction_scale=(1.0, 1.0), position_error=0.0,
                               yaw_error=0.0, joint_error=0.05, stiffness_scale=(1.0, 1.0))


@pytest.fixture(scope="module")
def real(ycb_dir):
    with build_world(perturbed_world("chips_can", "free", PerturbationSpec(), ycb_dir,
                                     seed=11)) as executor:
        yield executor


@pytest.fixture(scope="module")
def exact(ycb_dir):
    with build_world(perturbed_world("chips_can", "free", PerturbationSpec.none(), ycb_dir,
                                     seed=11)) as executor:
        yield executor


def test_spec_validates_and_round_trips() -> None:
    spec = PerturbationSpec(position_error=0.002, friction_scale=(0.4, 0.9))
    assert PerturbationSpec.from_dict(spec.as_dict()) == spec
    with pytest.raises(ValueError, match="friction_scale"):
        PerturbationSpec(friction_scale=(0.9, 0.4))
    with pytest.raises(ValueError, match="joint_error"):
        PerturbationSpec(joint_error=-0.1)


def test_draws_are_seeded_by_pose_and_attempt(real) -> None:
    pose = top_grasp_pose(real.base, gap=0.01)
    first, again = real.draw(pose, 2), real.draw(pose, 2)
    np.testing.assert_array_equal(first.offset, again.offset)
    assert first.friction == again.friction
    other = real.draw(pose, 3)
    assert not np.array_equal(first.offset, other.offset)
    spec = real.spec
    low, high = spec.friction_scale
    draws = [real.draw(pose, a) for a in range(200)]
    frictions = np.array([d.friction for d in draws]) / real.nominal_friction
    assert frictions.min() >= low and frictions.max() <= high
    offsets = np.array([d.offset for d in draws])
    # 400 normal draws: the sample deviation is within 15 % of the specified one.
    assert offsets.std() == pytest.approx(spec.position_error, rel=0.15)


def test_no_perturbation_equals_the_simulation(exact, ycb_dir) -> None:
    with SimExecutor.build("chips_can", ycb_dir=ycb_dir, seed=11, sensing="tactile",
                               tactile=TactileSpec(noise_std=0.0)) as simulation:
        pose = top_grasp_pose(simulation, gap=0.01, roll=0.3)
        expected = simulation.execute(pose)
    measured = exact.execute(pose)
    assert len(measured.tactile_contacts) == len(expected.tactile_contacts) == 3
    for a, b in zip(measured.tactile_contacts, expected.tactile_contacts, strict=True):
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_allclose(a.normal, b.normal, atol=1e-12)
        assert a.force == b.force
    np.testing.assert_array_equal(measured.joint_angles, expected.joint_angles)


def test_joint_error_moves_contacts_by_the_jacobian(ycb_dir) -> None:
    with build_world(perturbed_world("chips_can", "free", JOINTS_ONLY, ycb_dir,
                                     seed=5)) as real, \
            SimExecutor.build("chips_can", ycb_dir=ycb_dir, seed=5, sensing="tactile",
                                  tactile=TactileSpec(noise_std=0.0)) as simulation:
        pose = top_grasp_pose(simulation, gap=0.01)
        truth = simulation.execute(pose)
        measured = real.execute(pose)
        dq = real.draw(pose).joint_error
        axes = {}
        for link in range(real.hand_spec.n_joints):
            hand, client = real.base.scene.hand, real.base.scene.client
            state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                                   physicsClientId=client)
            local = p.getJointInfo(hand.body, link, physicsClientId=client)[13]
            axes[link] = Rotation.from_quat(state[5]).apply(local)
    assert np.abs(dq).max() > 0
    np.testing.assert_allclose(measured.joint_angles - truth.joint_angles, dq, atol=1e-12)
    jacobian = truth.true_jacobian
    for i, (a, b) in enumerate(zip(measured.true_contacts, truth.true_contacts, strict=True)):
        np.testing.assert_allclose(a.position - b.position, jacobian[3 * i: 3 * i + 3] @ dq,
                                   atol=1e-12)
        # A finger's normal turns about its joint axes by its joints' errors.
        proximal, distal = 2 * b.finger, 2 * b.finger + 1
        turned = Rotation.from_rotvec(axes[distal] * dq[distal]).apply(
            Rotation.from_rotvec(axes[proximal] * dq[proximal]).apply(np.array(b.normal)))
        np.testing.assert_allclose(a.normal, turned, atol=1e-9)
        assert np.dot(a.normal, b.normal) < 1.0 - 1e-6


def test_pose_error_is_a_rigid_planar_motion_of_the_contacts(ycb_dir) -> None:
    spec = PerturbationSpec(taxel_noise=0.0, friction_scale=(1.0, 1.0), position_error=0.004,
                            yaw_error=0.05, joint_error=0.0, stiffness_scale=(1.0, 1.0))
    with build_world(perturbed_world("chips_can", "free", spec, ycb_dir, seed=2)) as real:
        pose = top_grasp_pose(real.base, gap=0.03)
        draw = real.draw(pose)
        simulated = real.base.execute(real.simulated_pose(pose, draw))
        measured = real.execute(pose)
    assert len(simulated.true_contacts) >= 2
    a = np.array([c.position for c in measured.true_contacts])
    b = np.array([c.position for c in simulated.true_contacts])
    # Distances between contacts are kept; heights are unchanged by a planar motion.
    np.testing.assert_allclose(np.linalg.norm(a[:, None] - a[None], axis=-1),
                               np.linalg.norm(b[:, None] - b[None], axis=-1), atol=1e-12)
    np.testing.assert_allclose(a[:, 2], b[:, 2], atol=1e-12)
    centroid_shift = a.mean(axis=0)[:2] - b.mean(axis=0)[:2]
    assert np.linalg.norm(centroid_shift) > 0.0
    # The robot keeps believing the object is where it was.
    np.testing.assert_array_equal(real.object_center, real.base.object_center)


def test_friction_is_set_per_execution_and_restored(real) -> None:
    pose = top_grasp_pose(real.base, gap=0.01)
    seen = []
    original = real.base.execute

    def spy(*args, **kwargs):
        seen.append(real.base.scene.friction)
        return original(*args, **kwargs)

    real.base.execute = spy
    try:
        real.execute(pose, attempt=4)
    finally:
        del real.base.execute
    assert seen == [pytest.approx(real.draw(pose, 4).friction)]
    # Read independently of the scene's accessor, straight from the engine.
    scene = real.base.scene
    after = p.getDynamicsInfo(scene.object, -1, physicsClientId=scene.client)[1]
    assert after == real.nominal_friction


def test_lift_separates_a_good_grasp_from_a_one_fingertip_grasp(exact, real) -> None:
    good = top_grasp_pose(exact.base, gap=0.01)
    # Beside the can with soft fingers: only one finger's closing plane crosses the can.
    bad = top_grasp_pose(exact.base, gap=0.01, offset=(0.0, 0.045), stiffness=0.1)
    assert len(exact.execute(bad).true_contacts) == 1
    assert exact.lift(good).success
    assert not exact.lift(bad).success
    # In the perturbed world the one-fingertip grasp never holds either.
    assert not any(real.lift(bad, attempt=a).success for a in range(3))
