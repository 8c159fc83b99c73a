"""Described grippers closing under the closing law, held in the air with gravity off.

The figures they are checked against come from outside the code under test: the ORIGINAL
``pybullet_data`` URDFs (the Panda's finger limits; where the PR2's fingers first touch a box,
found by sweeping the original URDF's joints in PyBullet), the box's own width, and the
description's force limits (70 N per Panda finger, Franka's data sheet; 3 N·m per PR2 finger),
which a finger at rest against a box must press with.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data
import pytest

from graspbo.robots import DescribedHand, describe_robot
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.hand_body import HandBody, hold_palm, load_hand

DATA = Path(pybullet_data.getDataPath())
TIME_STEP = 1.0 / 240.0
#: A palm pose that is not the identity, so that the palm frame's offset is exercised.
PALM_POSITION = np.array([0.3, -0.2, 1.0])
PALM_QUATERNION = np.array(p.getQuaternionFromEuler([0.4, -0.3, 1.1]))


@pytest.fixture
def client() -> Iterator[int]:
    client = p.connect(p.DIRECT)
    p.setPhysicsEngineParameter(fixedTimeStep=TIME_STEP, numSolverIterations=50,
                                physicsClientId=client)
    p.setGravity(0.0, 0.0, 0.0, physicsClientId=client)  # the springs alone
    try:
        yield client
    finally:
        p.disconnect(client)


def _pose(position, orientation) -> np.ndarray:
    frame = np.eye(4)
    frame[:3, :3] = np.array(p.getMatrixFromQuaternion(list(orientation))).reshape(3, 3)
    frame[:3, 3] = position
    return frame


PALM = _pose(PALM_POSITION, PALM_QUATERNION)


def _held_hand(client: int, robot: str) -> tuple[DescribedHand, HandBody]:
    spec = DescribedHand.from_description(describe_robot(robot))
    hand = load_hand(client, spec, PALM_POSITION, PALM_QUATERNION)
    hold_palm(hand, PALM_POSITION, PALM_QUATERNION)
    return spec, hand


def _box_in_palm(client: int, centre: np.ndarray, half_extents: list[float],
                 mass: float = 0.0) -> int:
    """A box at ``centre`` (palm frame), its axes the palm's: static, or free of ``mass``."""
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half_extents, physicsClientId=client)
    world = PALM @ np.append(centre, 1.0)
    return p.createMultiBody(mass, shape, -1, world[:3].tolist(), PALM_QUATERNION.tolist(),
                             physicsClientId=client)


def _close(client: int, spec: DescribedHand, hand: HandBody, seconds: float = 1.5,
           box: int | None = None, record: int = 20) -> list[list[tuple]]:
    """Run the closing law for ``seconds``; the hand-box contacts of the last ``record``
    steps."""
    law = ClosingLaw(spec)
    steps = round(seconds / TIME_STEP)
    contacts = []
    for step in range(steps):
        law.apply(hand, step * TIME_STEP)
        p.stepSimulation(physicsClientId=client)
        if box is not None and step >= steps - record:
            contacts.append(p.getContactPoints(hand.body, box, physicsClientId=client))
    return contacts


def _normal_force(contacts: list[list[tuple]], link: int) -> float:
    """Mean total normal force on one hand link over the recorded steps, N."""
    return float(np.mean([sum(c[9] for c in step if c[3] == link) for step in contacts]))


def _palm_stayed(hand: HandBody) -> None:
    position, orientation = hand.palm_pose()
    assert np.linalg.norm(position - PALM_POSITION) < 1e-3
    assert abs(abs(float(np.dot(orientation, PALM_QUATERNION))) - 1.0) < 1e-6


def _original_joint_limits(urdf: Path, names: tuple[str, ...]) -> np.ndarray:
    """(lower, upper) of joints of an original URDF, as PyBullet reads them, shape (n, 2)."""
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(urdf), useFixedBase=True, physicsClientId=client)
        infos = {info[1].decode(): info for info in
                 (p.getJointInfo(body, j, physicsClientId=client)
                  for j in range(p.getNumJoints(body, physicsClientId=client)))}
        return np.array([[infos[name][8], infos[name][9]] for name in names])
    finally:
        p.disconnect(client)


# ---------------------------------------------------------------------------- Panda
PANDA_FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def test_free_panda_gripper_closes_to_the_urdf_lower_limits(client: int) -> None:
    spec, hand = _held_hand(client, "panda")
    assert spec.joint_names == PANDA_FINGERS
    limits = _original_joint_limits(DATA / "franka_panda" / "panda.urdf", PANDA_FINGERS)
    np.testing.assert_allclose(limits, [[0.0, 0.04], [0.0, 0.04]])
    np.testing.assert_allclose(hand.joint_angles(), limits[:, 1], atol=1e-9)  # loaded open
    _close(client, spec, hand)
    np.testing.assert_allclose(hand.joint_angles(), limits[:, 0], atol=2e-3)
    _palm_stayed(hand)


@pytest.mark.parametrize("width", [0.05, 0.03])
def test_panda_fingers_stop_on_a_box_at_half_its_width(client: int, width: float) -> None:
    spec, hand = _held_hand(client, "panda")
    # The fingers slide along the palm's y; their flat pads (finger.obj, y = 0 face) run from
    # 35 to 54 mm beyond the finger joints' origin, the palm frame. The box is free (gravity is
    # off): it comes to rest only where the two fingers press it equally, as one drive closes
    # both (on a fixed box the split between two rigidly coupled fingers is the contacts').
    box = _box_in_palm(client, np.array([0.0, 0.0, 0.0445]), [0.01, width / 2, 0.008], 0.1)
    contacts = _close(client, spec, hand, box=box)
    np.testing.assert_allclose(hand.joint_angles(), [width / 2, width / 2], atol=2e-3)
    np.testing.assert_allclose(hand.joint_velocities(), 0.0, atol=1e-3)
    for link in (0, 1):  # body link j is the child of hand joint j: the two fingers
        assert _normal_force(contacts, link) == pytest.approx(70.0, rel=0.1)
    _palm_stayed(hand)


# ---------------------------------------------------------------------------- PR2 gripper
PR2_FINGERS = ("left_gripper_joint", "right_gripper_joint")
#: The box between the PR2's fingers: 40 mm wide across them, 20 x 20 mm otherwise, its centre
#: 105 mm beyond the hinges (the fingertip boxes' centre in the URDF).
PR2_BOX_CENTRE = 0.105
PR2_BOX_HALF = [0.01, 0.02, 0.01]


def _original_pr2_first_touch() -> np.ndarray:
    """Each PR2 finger's angle at which the ORIGINAL URDF's finger first touches the box,
    closing from open: a sweep of PyBullet's own model, no graspbo code."""
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(DATA / "pr2_gripper.urdf"), useFixedBase=True,
                          physicsClientId=client)
        infos = [p.getJointInfo(body, j, physicsClientId=client)
                 for j in range(p.getNumJoints(body, physicsClientId=client))]
        # The pole runs along its +x; the hinges are at x = 0.2 (the description's palm), the
        # fingers open across y; the box is the one of the test, in the pole's frame.
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[PR2_BOX_HALF[2],
                                                                PR2_BOX_HALF[1],
                                                                PR2_BOX_HALF[0]],
                                       physicsClientId=client)
        box = p.createMultiBody(0.0, shape, -1, [0.2 + PR2_BOX_CENTRE, 0.0, 0.0],
                                physicsClientId=client)
        touches = []
        for name in PR2_FINGERS:
            joint = next(info[0] for info in infos if info[1].decode() == name)
            finger = [info[0] for info in infos  # the finger link and its fixed tip
                      if info[0] == joint or (info[16] == joint and info[2] == p.JOINT_FIXED)]
            for other in (info[0] for info in infos if info[2] == p.JOINT_REVOLUTE):
                p.resetJointState(body, other, float(infos[other][9]), physicsClientId=client)
            for angle in np.linspace(infos[joint][9], infos[joint][8], 5481):
                p.resetJointState(body, joint, float(angle), physicsClientId=client)
                p.performCollisionDetection(physicsClientId=client)
                if any(point[8] < 0.0 for link in finger for point in
                       p.getClosestPoints(body, box, 0.01, link, -1, physicsClientId=client)):
                    touches.append(float(angle))
                    break
            else:
                raise AssertionError(f"{name} never touches the box")
        return np.array(touches)
    finally:
        p.disconnect(client)


def test_free_pr2_gripper_closes(client: int) -> None:
    spec, hand = _held_hand(client, "pr2-gripper")
    assert spec.joint_names == PR2_FINGERS
    limits = _original_joint_limits(DATA / "pr2_gripper.urdf", PR2_FINGERS)
    np.testing.assert_allclose(hand.joint_angles(), limits[:, 1], atol=1e-9)
    _close(client, spec, hand, seconds=2.0)
    # 0.55 rad of travel closed to within 0.02 rad (about 2 mm at the 0.1 m fingertip).
    np.testing.assert_allclose(hand.joint_angles(), limits[:, 0], atol=0.02)
    _palm_stayed(hand)


def test_pr2_fingers_close_on_a_box_and_both_touch_it(client: int) -> None:
    spec, hand = _held_hand(client, "pr2-gripper")
    box = _box_in_palm(client, np.array([0.0, 0.0, PR2_BOX_CENTRE]), PR2_BOX_HALF)
    contacts = _close(client, spec, hand, seconds=2.0, box=box)
    limits = _original_joint_limits(DATA / "pr2_gripper.urdf", PR2_FINGERS)
    angles = hand.joint_angles()
    assert np.all(angles > limits[:, 0] + 0.1) and np.all(angles < limits[:, 1] - 0.1)
    # Each finger rests where the original URDF's finger meets the box (to 0.01 rad: 1 mm at
    # the 0.1 m fingertip). The two differ: the URDF's right fingertip boxes are not the
    # mirror image of the left one.
    np.testing.assert_allclose(angles, _original_pr2_first_touch(), atol=0.01)
    for link in (0, 1):
        assert all(any(c[3] == link and c[9] > 1.0 for c in step) for step in contacts)
        # At rest, the contact forces' moment about the finger's hinge balances the joint's
        # clipped spring: the described 3 N·m.
        hinge = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=client)
        origin = np.array(hinge[4])
        axis = np.array(p.getMatrixFromQuaternion(hinge[5])).reshape(3, 3) @ np.array(
            p.getJointInfo(hand.body, link, physicsClientId=client)[13])
        moments = []
        for step in contacts:
            moment = 0.0
            for c in step:
                if c[3] != link:
                    continue
                force = (c[9] * np.array(c[7]) + c[10] * np.array(c[11])
                         + c[12] * np.array(c[13]))
                # The normal points from the box (B) to the finger (A): the force on A is +n.
                moment += float(np.cross(np.array(c[5]) - origin, force) @ axis)
            moments.append(moment)
        assert abs(float(np.mean(moments))) == pytest.approx(3.0, rel=0.05)
    _palm_stayed(hand)


# ---------------------------------------------------------------------------- in the executor
@pytest.mark.parametrize("yaw", [0.0, np.pi / 2])
def test_panda_in_the_executor_pinches_and_lifts_the_lego(yaw: float) -> None:
    """A top-down Panda pinch of the Lego brick in the executor's world (gravity on, the
    table): both fingers on its faces, at half its width apart, each at the 70 N limit."""
    from graspbo.outcome import GraspPose
    from graspbo.sim.executor import SimExecutor

    # The brick's collision box in its URDF: 32 mm square (x and, turned up, z), 23 mm tall.
    size = [float(v) for v in ET.parse(DATA / "lego" / "lego.urdf").getroot().find(
        "link/collision/geometry/box").get("size").split()]  # type: ignore[union-attr]
    assert size[0] == size[2]
    half_width = size[0] / 2
    hand = DescribedHand.from_description(describe_robot("panda"))
    with SimExecutor.build("lego", "free", hand=hand) as executor:
        scene = executor.scene  # the brick as it rests, PyBullet's own bounding box
        lower, upper = (np.array(bound) for bound in p.getAABB(
            scene.object, -1, physicsClientId=scene.client))
        centre = (lower + upper) / 2
        # Palm +z straight down, turned by yaw about world z; the pads' flat part is 35 to
        # 54 mm below the palm, so a palm 35 mm above the brick's top holds it by its sides.
        down = p.multiplyTransforms([0, 0, 0], p.getQuaternionFromEuler([0, 0, yaw]),
                                    [0, 0, 0], [1.0, 0.0, 0.0, 0.0])[1]
        palm = _pose([centre[0], centre[1], upper[2] + 0.035], down)
        across = palm[:3, 1]  # the fingers slide along the palm's y
        outcome = executor.execute(GraspPose(palm[:3, 3], np.array(down)), lift=True)
    assert outcome.feasible, outcome.infeasible_reason
    assert sorted(contact.finger for contact in outcome.true_contacts) == [0, 1]
    for contact in outcome.true_contacts:
        assert contact.force == pytest.approx(70.0, rel=0.1)
        offset = float((np.asarray(contact.position) - centre) @ across)
        assert abs(offset) == pytest.approx(half_width, abs=2e-3)
    np.testing.assert_allclose(outcome.joint_angles, [half_width, half_width], atol=2e-3)
    assert outcome.lift is not None and outcome.lift.success, outcome.lift


@pytest.mark.slow
def test_panda_on_its_arm_pinches_and_lifts_the_lego() -> None:
    """The same pinch with the gripper on the Panda arm (the world of ``--robot panda --mode
    arm``; building it builds the arm's capability map, seconds): reached, both fingers on the
    brick at the force limit, lifted."""
    from graspbo.outcome import GraspPose
    from graspbo.world import RobotSpec, WorldSpec, build_world
    from graspbo.world.spec import ObjectSpec

    executor = build_world(WorldSpec(object=ObjectSpec(source="lego"),
                                     robot=RobotSpec(name="panda", mount="arm")))
    try:
        scene = executor.scene  # type: ignore[attr-defined]
        lower, upper = (np.array(bound) for bound in p.getAABB(
            scene.object, -1, physicsClientId=scene.client))
        centre = (lower + upper) / 2
        down = np.array([1.0, 0.0, 0.0, 0.0])  # palm +z straight down
        outcome = executor.execute(GraspPose(np.array([centre[0], centre[1], upper[2] + 0.035]),
                                             down), lift=True)
    finally:
        executor.close()
    assert outcome.feasible, outcome.infeasible_reason
    forces = {0: 0.0, 1: 0.0}
    for contact in outcome.true_contacts:
        forces[contact.finger] += contact.force
    assert forces == pytest.approx({0: 70.0, 1: 70.0}, rel=0.1)
    np.testing.assert_allclose(outcome.joint_angles, [0.016, 0.016], atol=2e-3)  # 32 mm brick
    assert outcome.lift is not None and outcome.lift.success, outcome.lift
