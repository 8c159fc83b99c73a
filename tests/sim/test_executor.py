"""Free-hand grasp execution with real physics on the real YCB meshes."""

from __future__ import annotations

import resource

import numpy as np
import pybullet as p
import pytest

from graspbo.grasp import DEFAULT_FRICTION, force_closure
from graspbo.objective import make_evaluation
from graspbo.outcome import FAILURE_REASONS, GraspPose
from graspbo.sim.executor import SimExecutor, top_grasp_pose
from graspbo.sim.lift import LiftSettings

FINGERTIPS = {"finger0_distal", "finger1_distal", "thumb_distal"}


@pytest.fixture(scope="module")
def chips(ycb_dir) -> SimExecutor:
    with SimExecutor.build("chips_can", ycb_dir=ycb_dir, sensing="tactile", seed=7) as executor:
        yield executor


@pytest.fixture(scope="module")
def mug(ycb_dir) -> SimExecutor:
    with SimExecutor.build("ycb_mug", ycb_dir=ycb_dir) as executor:
        yield executor


def _assert_three_fingertip_force_closure(executor: SimExecutor, pose: GraspPose) -> None:
    outcome = executor.execute(pose, lift=True)
    assert outcome.feasible and outcome.failure is None
    assert outcome.n_colliding_links == 0
    assert {c.link for c in outcome.true_contacts} == FINGERTIPS
    for contact in outcome.true_contacts:
        # The normal points into the object: toward the object's vertical axis.
        to_axis = executor.object_center[:2] - contact.position[:2]
        assert np.dot(contact.normal[:2], to_axis) > 0.0
        assert contact.force > 0.5
    assert force_closure(list(outcome.true_contacts), mu=DEFAULT_FRICTION,
                         center=outcome.object_center, torque_scale=outcome.torque_scale)
    assert outcome.lift is not None and outcome.lift.success, outcome.lift
    assert outcome.lift.rise == pytest.approx(0.10, abs=0.01)


def test_centred_top_grasp_of_chips_can_holds_and_lifts(chips: SimExecutor) -> None:
    _assert_three_fingertip_force_closure(chips, top_grasp_pose(chips, gap=0.01))


def test_centred_top_grasp_of_mug_holds_and_lifts(mug: SimExecutor) -> None:
    # Fingers across the mug's body (the handle points along world x).
    _assert_three_fingertip_force_closure(mug, top_grasp_pose(mug, gap=0.03, roll=np.pi / 2))


def test_object_rests_on_table_with_known_bounds(chips: SimExecutor) -> None:
    lower, upper = chips.object_bounds
    assert lower[2] == pytest.approx(0.0, abs=1e-3)
    # YCB chips can: 74.7 mm across after the URDF's scale, 241.6 mm tall.
    np.testing.assert_allclose(upper - lower, [0.0747, 0.0747, 0.2416], atol=0.003)
    assert np.all(chips.object_center > lower) and np.all(chips.object_center < upper)
    half_diagonal = np.linalg.norm(upper - lower) / 2
    assert 0.5 * half_diagonal < chips.torque_scale <= 1.5 * half_diagonal


def test_an_object_that_rolls_while_settling_rests_with_its_real_bottom() -> None:
    # PyBullet's blob 241 rolls as it settles; Bullet's box of its turned hull then reaches
    # centimetres below the table it rests on
    import pybullet_data

    from graspbo.sim.settled import RESTING_TOLERANCE

    blob = f"{pybullet_data.getDataPath()}/random_urdfs/241/241.urdf"
    with SimExecutor.build(blob, "free") as executor:
        scene = executor.scene
        top = scene.table_spec.top_height
        box_low, _ = p.getAABB(scene.object, -1, physicsClientId=scene.client)
        assert box_low[2] < top - 2 * RESTING_TOLERANCE
        touching = p.getContactPoints(scene.object, scene.table, physicsClientId=scene.client)
        lowest_contact = min(row[5][2] for row in touching)  # on the object
        lower, upper = executor.object_bounds
        assert lower[2] == pytest.approx(lowest_contact, abs=3e-3)
        assert lower[2] == pytest.approx(top, abs=3e-3)
        assert np.all(lower < executor.object_center) and np.all(executor.object_center < upper)


def test_far_pose_gives_no_contact(chips: SimExecutor) -> None:
    _, upper = chips.object_bounds
    pose = GraspPose(position=[upper[0] + 0.4, 0.0, 0.3], orientation=[1.0, 0.0, 0.0, 0.0])
    outcome = chips.execute(pose)
    assert outcome.feasible and outcome.failure is None
    assert outcome.colliding_links == ()
    assert outcome.true_contacts == () and outcome.all_contacts == ()
    assert outcome.tactile_contacts == ()
    assert outcome.object_displacement < 1e-3
    assert chips.lift(pose).reason == "not_grasped"


def test_pose_inside_object_counts_colliding_links_and_still_closes(
        chips: SimExecutor) -> None:
    _, upper = chips.object_bounds
    pose = GraspPose(position=[0.0, 0.0, upper[2] - 0.005], orientation=[1.0, 0.0, 0.0, 0.0])
    outcome = chips.execute(pose)
    assert outcome.feasible and outcome.failure is None
    assert outcome.n_colliding_links > 0
    assert "palm" in outcome.colliding_links
    # The fingers closed from their preshape and the contacts were recorded.
    assert np.abs(outcome.joint_angles - chips.hand_spec.preshape_angles).max() > 0.1
    assert len(outcome.true_contacts) == 3
    # Eq. 8 then scores the grasp by its metric plus alpha AR, above y_simple.
    evaluation = make_evaluation("ar")(outcome)
    assert evaluation.Q_f == 1.0
    assert evaluation.y == pytest.approx(evaluation.y_simple + 0.1 * evaluation.AR)
    assert evaluation.y > evaluation.y_simple


def test_open_hand_touching_table_is_infeasible(chips: SimExecutor) -> None:
    pose = GraspPose(position=[0.3, 0.0, 0.05], orientation=[1.0, 0.0, 0.0, 0.0])
    outcome = chips.execute(pose)
    assert not outcome.feasible
    assert outcome.infeasible_reason == "workbench_collision"


def test_same_pose_twice_gives_identical_outcome(chips: SimExecutor) -> None:
    pose = top_grasp_pose(chips, gap=0.012, offset=(0.002, -0.003))
    first = chips.execute(pose)
    chips.execute(top_grasp_pose(chips, gap=0.02, offset=(0.01, 0.0)))  # a different history
    second = chips.execute(pose)
    assert len(first.all_contacts) == len(second.all_contacts) > 0
    for a, b in zip(first.all_contacts, second.all_contacts, strict=True):
        assert a.link == b.link
        np.testing.assert_array_equal(a.position, b.position)
        assert a.force == b.force
    np.testing.assert_array_equal(first.joint_angles, second.joint_angles)
    np.testing.assert_array_equal(first.taxels, second.taxels)


def test_one_fingertip_contact_fails_the_lift(chips: SimExecutor) -> None:
    # Beside the can with soft fingers: only one finger's closing plane crosses the can.
    pose = top_grasp_pose(chips, gap=0.01, offset=(0.0, 0.045), stiffness=0.1)
    outcome = chips.execute(pose, lift=True)
    assert outcome.n_colliding_links == 0
    assert len(outcome.true_contacts) == 1
    assert outcome.lift is not None and not outcome.lift.success


def test_taxels_sum_to_the_contact_normal_force(chips: SimExecutor) -> None:
    # Soft fingers keep every taxel below saturation.
    pose = top_grasp_pose(chips, gap=0.01, stiffness=0.1)
    outcome = chips.execute(pose)
    spec = chips.tactile.spec
    assert outcome.taxels.shape == (3, 4, 4, 3)
    assert np.abs(outcome.taxels).max() < spec.saturation
    assert len(outcome.true_contacts) == 3
    for contact in outcome.true_contacts:
        finger = contact.finger
        link = chips.hand_spec.distal_links[finger]
        state = p.getLinkState(chips.scene.hand.body, link, computeForwardKinematics=1,
                               physicsClientId=chips.scene.client)
        rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        shear_x, shear_y, normal = outcome.taxels[finger].reshape(-1, 3).sum(axis=0)
        # Taxel axes: x along the pad width (link y), y along its length (link z), z into the
        # pad (link +x). The summed reading is the force of the object on the pad.
        on_pad = rotation @ np.array([normal, shear_x, shear_y])
        measured = float(-on_pad @ contact.normal)
        active = np.count_nonzero(outcome.taxels[finger, ..., 2])
        tolerance = 4 * spec.noise_std * np.sqrt(max(active, 1)) + 16 * spec.threshold
        assert measured == pytest.approx(contact.force, abs=tolerance)
    assert {c.finger for c in outcome.tactile_contacts} == {0, 1, 2}
    assert outcome.contacts == outcome.tactile_contacts


def test_contact_jacobian_matches_finite_differences(chips: SimExecutor) -> None:
    outcome = chips.execute(top_grasp_pose(chips, gap=0.01))
    jacobian = outcome.true_jacobian
    assert jacobian.shape == (3 * len(outcome.true_contacts), chips.hand_spec.n_joints)
    hand = chips.scene.hand
    q = hand.joint_angles()
    step = 1e-3  # PyBullet reports link poses in single precision
    for i, contact in enumerate(outcome.true_contacts):
        link = chips.hand_spec.link_names.index(contact.link)
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=chips.scene.client)
        rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        local = rotation.T @ (contact.position - np.array(state[4]))
        numeric = np.zeros((3, len(q)))
        for j in range(len(q)):
            points = []
            for sign in (1.0, -1.0):
                shifted = q.copy()
                shifted[j] += sign * step
                hand.reset_joints(shifted)
                moved = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                                       physicsClientId=chips.scene.client)
                moved_rotation = np.array(p.getMatrixFromQuaternion(moved[5])).reshape(3, 3)
                points.append(np.array(moved[4]) + moved_rotation @ local)
            numeric[:, j] = (points[0] - points[1]) / (2 * step)
        hand.reset_joints(q)
        np.testing.assert_allclose(jacobian[3 * i: 3 * i + 3], numeric, atol=2e-5)


def test_physics_fault_becomes_failure_not_exception(chips: SimExecutor,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(chips.scene, "object_position", lambda: np.full(3, np.nan))
    outcome = chips.execute(top_grasp_pose(chips, gap=0.01))
    assert outcome.failure == "physics_nan"
    assert outcome.failure in FAILURE_REASONS


@pytest.mark.slow
def test_three_hundred_evaluations_do_not_grow_memory(ycb_dir) -> None:
    def rss_mb() -> float:
        with open("/proc/self/statm") as stream:
            return int(stream.read().split()[1]) * resource.getpagesize() / 2**20

    with SimExecutor.build("chips_can", ycb_dir=ycb_dir, lift=LiftSettings()) as executor:
        poses = [top_grasp_pose(executor, gap=0.01 + 0.002 * (i % 5),
                                offset=(0.0, 0.002 * (i % 7)))
                 for i in range(300)]
        assert len(executor.execute(poses[-1]).true_contacts) == 3
        for pose in poses[:20]:
            executor.execute(pose)
        before = rss_mb()
        for pose in poses:
            executor.execute(pose)
        after = rss_mb()
    assert after - before < 5.0


def test_render_gives_a_png_with_two_views(chips: SimExecutor) -> None:
    png = chips.render(top_grasp_pose(chips, gap=0.01), width=96, height=64)
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    assert (width, height) == (192, 64)
