"""A described robot's hand in MuJoCo: the Panda gripper (and the PR2's) built from its URDF part.

The figures come from outside the MuJoCo code: PyBullet loading the same URDF part (where each
link is for a palm pose), the ORIGINAL URDF's joint limits (0 to 40 mm per Panda finger), a
box's own width, the description's 70 N finger force (Franka's data sheet), and PyBullet's
outcome of the same pose in the same world.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import mujoco
import numpy as np
import pybullet as p
import pytest

from graspbo.engines.mujoco.closing import command, set_law
from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.executor import Executor
from graspbo.outcome import GraspOutcome, GraspPose
from graspbo.robots import DescribedHand, describe_robot
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.hand_body import load_hand
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

PANDA = DescribedHand.from_description(describe_robot("panda"))
PR2 = DescribedHand.from_description(describe_robot("pr2-gripper"))
#: Palm +z straight down (a half turn about x), quaternion (x, y, z, w): the fingers then slide
#: along world y.
DOWN = np.array([1.0, 0.0, 0.0, 0.0])
#: The Panda's flat pads run from 35 to 54 mm beyond the palm frame (finger.obj): a palm this
#: far above an object's top holds it by its sides with the pads' upper part.
PAD_START = 0.035
#: The described finger force, N.
FINGER_FORCE = 70.0


def _box_urdf(directory: Path, size: tuple[float, float, float], mass: float = 0.1) -> Path:
    box = f'<box size="{size[0]} {size[1]} {size[2]}"/>'
    path = directory / f"box_{size[0]}_{size[1]}_{size[2]}.urdf"
    path.write_text(
        f'<?xml version="1.0"?><robot name="box"><link name="base_link">'
        '<contact><lateral_friction value="0.5"/></contact>'
        f'<inertial><origin xyz="0 0 0"/><mass value="{mass}"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
        f"<visual><geometry>{box}</geometry></visual>"
        f"<collision><geometry>{box}</geometry></collision></link></robot>")
    return path


def _finger_forces(outcome: GraspOutcome) -> dict[int, float]:
    """Total normal force on each finger (the contacts of a pad come one per contact cell)."""
    forces: dict[int, float] = {}
    for contact in outcome.true_contacts:
        assert contact.finger is not None
        forces[contact.finger] = forces.get(contact.finger, 0.0) + contact.force
    return forces


def _top(executor: Executor, gap: float) -> GraspPose:
    lower, upper = executor.object_bounds
    centre = (lower + upper) / 2.0
    return GraspPose(position=np.array([centre[0], centre[1], upper[2] + gap]),
                     orientation=DOWN)


@pytest.fixture(scope="module")
def lego_panda() -> Iterator[MujocoExecutor]:
    with MujocoExecutor.build("lego", "free", hand=PANDA) as executor:
        yield executor


# ---------------------------------------------------------------------------- the model
@pytest.mark.parametrize("hand", [PANDA, PR2], ids=["panda", "pr2-gripper"])
def test_bodies_sit_where_pybullet_puts_the_links_of_the_same_urdf(hand: DescribedHand) -> None:
    """The palm at a pose that is not the identity and the joints half closed: every MuJoCo
    finger body's frame is the PyBullet link frame of the same URDF part, fixed links
    merged, and the joints are the description's, in its order, with the URDF's ranges."""
    position = np.array([0.3, -0.2, 0.9])
    quaternion = np.array(p.getQuaternionFromEuler([0.4, -0.3, 1.1]))
    angles = (hand.preshape_angles + hand.target_angles) / 2.0
    with MujocoExecutor.build("lego", "free", hand=hand) as executor:
        scene = executor.scene
        model = scene.model
        names = [model.joint(int(j)).name for j in range(model.njnt)
                 if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE]
        assert tuple(names) == hand.joint_names
        np.testing.assert_allclose(model.jnt_range[scene.joint_ids],
                                   np.column_stack([hand.lower_limits, hand.upper_limits]))
        scene.place_palm(position, quaternion)
        scene.reset_joints(angles)
        mujoco.mj_kinematics(model, scene.data)
        mujoco_frames = [(scene.data.xpos[b].copy(), scene.data.xmat[b].reshape(3, 3).copy())
                         for b in scene.link_bodies]
    client = p.connect(p.DIRECT)
    try:
        body = load_hand(client, hand, position, quaternion)
        body.reset_joints(angles)
        np.testing.assert_allclose(body.palm_pose()[0], position, atol=1e-9)
        for link, (origin, rotation) in enumerate(mujoco_frames):
            state = p.getLinkState(body.body, link, computeForwardKinematics=1,
                                   physicsClientId=client)
            np.testing.assert_allclose(origin, state[4], atol=1e-6)
            expected = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            np.testing.assert_allclose(rotation, expected, atol=1e-6)
    finally:
        p.disconnect(client)


def test_the_actuators_push_the_closing_laws_torques(lego_panda: MujocoExecutor) -> None:
    """Along a closing in the air, every finger's actuator force is
    ``ClosingLaw.torques(q, qdot, t)``, joint by joint: following the reference, then
    clipped at the 70 N limit when the reference jumps to the closed posture."""
    scene = lego_panda.scene
    scene.place_palm(np.array([0.0, 0.0, 0.6]), DOWN)
    law = ClosingLaw(PANDA, 0.5)
    set_law(scene, law)
    clipped = False
    for step in range(200):
        t = step * scene.physics.time_step
        if step == 100:
            scene.reset_joints(PANDA.preshape_angles)
        if step >= 100:
            t += law.closing_duration
        command(scene, law, t)
        mujoco.mj_forward(scene.model, scene.data)
        expected = law.torques(scene.joint_angles(), scene.joint_velocities(), t)
        np.testing.assert_allclose(scene.data.actuator_force[scene.hand_actuators], expected,
                                   atol=1e-6)
        clipped |= bool(np.any(np.abs(expected) >= FINGER_FORCE - 1e-9))
        scene.step()
    assert clipped


# ---------------------------------------------------------------------------- closing
def test_free_panda_closes_to_the_urdf_lower_limits_in_air(lego_panda: MujocoExecutor) -> None:
    outcome = lego_panda.execute(_top(lego_panda, 0.3))
    assert outcome.feasible and outcome.failure is None
    assert outcome.true_contacts == () and outcome.taxels is None
    np.testing.assert_allclose(outcome.joint_angles, PANDA.lower_limits, atol=2e-3)
    np.testing.assert_allclose(PANDA.lower_limits, [0.0, 0.0])


@pytest.mark.parametrize("width", [0.05, 0.03])
def test_panda_fingers_stop_on_a_box_at_half_its_width(tmp_path: Path, width: float) -> None:
    """A 20 mm deep, 50 mm high box of ``width`` across the fingers, on the table: each finger
    rests at half the width and presses with the described 70 N."""
    urdf = _box_urdf(tmp_path, (0.02, width, 0.05))
    with MujocoExecutor.build(urdf, "free", hand=PANDA) as executor:
        outcome = executor.execute(_top(executor, PAD_START - 0.01))
    assert outcome.feasible and outcome.failure is None, outcome.failure
    np.testing.assert_allclose(outcome.joint_angles, [width / 2, width / 2], atol=2e-3)
    forces = _finger_forces(outcome)
    assert sorted(forces) == [0, 1]
    for force in forces.values():
        assert force == pytest.approx(FINGER_FORCE, rel=0.25)
    assert outcome.object_displacement < 0.002


def test_pr2_gripper_closes_in_air() -> None:
    """The PR2's revolute fingers: open at the URDF's upper limits, closed to the lower ones
    in the air (0.55 rad of travel, to within 0.02 rad: 2 mm at the 0.1 m fingertip)."""
    with MujocoExecutor.build("lego", "free", hand=PR2) as executor:
        executor.scene.place_palm(np.array([0.0, 0.0, 0.6]), DOWN)
        np.testing.assert_allclose(executor.scene.joint_angles(), PR2.upper_limits)
        outcome = executor.execute(_top(executor, 0.4))
    assert outcome.feasible and outcome.failure is None and outcome.true_contacts == ()
    np.testing.assert_allclose(outcome.joint_angles, PR2.lower_limits, atol=0.02)


# ---------------------------------------------------------------------------- the executor
def test_a_described_hand_on_an_arm_needs_its_arm_spec_in_mujoco() -> None:
    with pytest.raises(ValueError, match="on its arm in MuJoCo: not yet; use --engine pybullet"):
        MujocoExecutor.build("lego", "arm", hand=PANDA)


def test_panda_pinches_and_lifts_the_lego_in_mujoco_as_in_pybullet() -> None:
    """The executor contract of a described robot in MuJoCo, against PyBullet on the same
    world spec and pose: both fingers on the brick at the 70 N limit, the same finger
    positions to 2 mm, and a lift that holds. A palm 5 mm above the brick puts the 54 mm
    fingers into the table, which both engines refuse the same way."""
    outcomes: dict[str, tuple[GraspOutcome, GraspOutcome, np.ndarray]] = {}
    for engine in ("pybullet", "mujoco"):
        world = build_world(WorldSpec(ObjectSpec("lego"), RobotSpec(name="panda", mount="free"),
                                      engine=engine))
        try:
            assert world.finger_length == pytest.approx(PANDA.finger_length)
            low = world.execute(_top(world, 0.005))
            outcome = world.execute(_top(world, PAD_START), lift=True)
            lower, upper = world.object_bounds
            outcomes[engine] = (low, outcome, (upper - lower) / 2.0)
            references = world.metric_references(0.5, 8)
            assert references.uni > 0.0 and references.eps > 0.0
        finally:
            world.close()
    for engine, (low, outcome, half) in outcomes.items():
        assert not low.feasible and low.infeasible_reason == "workbench_collision", engine
        assert outcome.feasible and outcome.failure is None, (engine, outcome.failure)
        forces = _finger_forces(outcome)
        assert sorted(forces) == [0, 1], engine
        for force in forces.values():
            assert force == pytest.approx(FINGER_FORCE, rel=0.25), engine
        np.testing.assert_allclose(outcome.joint_angles, [half[1], half[1]], atol=2e-3)
        assert outcome.taxels is None and outcome.tactile_contacts == ()
        assert outcome.true_jacobian is not None and outcome.true_jacobian.shape[1] == 2
        assert outcome.lift is not None and outcome.lift.success, (engine, outcome.lift)
        assert outcome.lift.rise == pytest.approx(0.10, abs=0.01)
    np.testing.assert_allclose(outcomes["mujoco"][1].joint_angles,
                               outcomes["pybullet"][1].joint_angles, atol=2e-3)


#: Palm +z along world +x (a quarter turn about y): the hand comes at an object from its -x side,
#: the fingers sliding along world y.
SIDE = np.array([0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)])


@pytest.mark.parametrize("depth", [0.0, 0.01])
def test_a_panda_started_in_a_box_pushes_it_out_as_in_pybullet(tmp_path: Path,
                                                               depth: float) -> None:
    """A free Panda whose palm frame is ``depth`` inside a 100 g box's face (the hand's body
    in the box, n_j = 1): PyBullet pushes the box out of the palm and the fingers close on it
    and lift it; so does MuJoCo, the box moved as far to 5 mm. (At the stiff contact from the
    first step MuJoCo flung the box: 29 cm at the face, lost from 10 mm in.)"""
    urdf = _box_urdf(tmp_path, (0.06, 0.05, 0.1))
    moved = {}
    for engine in ("pybullet", "mujoco"):
        world = build_world(WorldSpec(ObjectSpec(str(urdf)), RobotSpec(name="panda", mount="free"),
                                      engine=engine))
        try:
            lower, upper = world.object_bounds
            centre = (lower + upper) / 2.0
            pose = GraspPose(position=np.array([lower[0] + depth, centre[1], centre[2]]),
                             orientation=SIDE)
            outcome = world.execute(pose, lift=True)
        finally:
            world.close()
        assert outcome.feasible and outcome.failure is None, (engine, outcome.failure)
        assert outcome.colliding_links, engine
        assert outcome.lift is not None and outcome.lift.success, (engine, outcome.lift)
        moved[engine] = outcome.object_displacement
    assert moved["mujoco"] == pytest.approx(moved["pybullet"], abs=0.005)


@pytest.mark.parametrize("hand", [PANDA, PR2], ids=["panda", "pr2-gripper"])
def test_metric_references_of_a_one_joint_finger_hand(hand: DescribedHand) -> None:
    """Finger 0 of both grippers has one joint: its single-contact Jacobian is one column,
    whose singular value ratio is 1 wherever the contact is off the joint's axis."""
    with MujocoExecutor.build("lego", "free", hand=hand) as executor:
        references = executor.metric_references(0.5, 8)
    assert references.uni == pytest.approx(1.0)
    assert references.eps > 0.0 and references.iso > 0.0


def test_a_described_hand_with_taxel_pads_senses_on_both_pads_in_mujoco() -> None:
    """The example WSG-50 (taxel patches on its pads) pinching the Lego brick under tactile
    sensing in MuJoCo: both pads read taxels, mirror images of each other (the brick's two
    edges load the same rows, at opposite ends of the patches' columns), one contact rebuilt
    per loaded 2x2 block of each flat pad, and the lift holds."""
    robot = str(Path(__file__).resolve().parents[2] / "examples" / "robots" / "wsg50.toml")
    world = build_world(WorldSpec(ObjectSpec("lego"), RobotSpec(name=robot, mount="free"),
                                  engine="mujoco", sensing="tactile"))
    try:
        # the 81 mm fingers' pads level with the brick's sides
        outcome = world.execute(_top(world, 0.065), lift=True)
    finally:
        world.close()
    assert outcome.feasible and outcome.failure is None, outcome.failure
    assert outcome.taxels is not None and outcome.taxels.shape == (2, 4, 4, 3)
    normal = outcome.taxels[..., 2]
    assert np.all(normal.sum(axis=(1, 2)) > 1.0)
    np.testing.assert_allclose(normal[0], normal[1, :, ::-1], atol=0.1)
    fingers = [c.finger for c in outcome.tactile_contacts]
    assert sorted(set(fingers)) == [0, 1] and fingers.count(0) == fingers.count(1)
    assert outcome.lift is not None and outcome.lift.success, outcome.lift
