"""Hand joints that follow another (a linkage, a gear, a URDF ``<mimic>``), in both engines.

The figures come from outside the code under test: the ``<mimic>`` tags of the URDFs (read
here with ElementTree), the Panda's finger limits, a box's own place, and the closed form of a
one-column Jacobian's condition number (1).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pybullet as p
import pybullet_data
import pytest

from graspbo.robots import DescribedHand, describe_robot
from graspbo.robots.description import load_description
from graspbo.robots.urdf_tree import RobotDescriptionError
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.hand_body import hold_palm, load_hand
from graspbo.world import ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec, build_world

PANDA_URDF = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"

#: The Panda's gripper, its second finger following the first (as its URDF's <mimic> says) or
#: driven by a spring of its own.
COUPLED_PANDA = """
name = "panda-coupled"
urdf = "pybullet_data:franka_panda/panda.urdf"

[hand]
root = "panda_hand"
palm = {{ xyz = [0.0, 0.0, 0.0584], rpy = [0.0, 0.0, 0.0] }}
finger_length = 0.05
closing_speed = 0.1
armature = 0.1

[[hand.joints]]
name = "panda_finger_joint1"
open = 0.04
closed = 0.0
stiffness = 10000.0
limit = 140.0

[[hand.joints]]
name = "panda_finger_joint2"
{joint2}

[[hand.fingers]]
name = "left"
joints = ["panda_finger_joint1"]
pad = "panda_leftfinger"

[[hand.fingers]]
name = "right"
joints = ["panda_finger_joint2"]
pad = "panda_rightfinger"
"""

#: Two revolute fingers on a plate, the second following the first at ratio -0.5, offset 0.1.
LINKED_URDF = """<robot name="linked">
  <link name="plate"><inertial><mass value="0.5"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.1 0.06 0.02"/></geometry></collision></link>
  <link name="a"><inertial><origin xyz="0 0 0.04"/><mass value="0.05"/>
    <inertia ixx="3e-5" iyy="3e-5" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.04"/><geometry><box size="0.01 0.02 0.08"/></geometry>
    </collision></link>
  <link name="b"><inertial><origin xyz="0 0 0.04"/><mass value="0.05"/>
    <inertia ixx="3e-5" iyy="3e-5" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.04"/><geometry><box size="0.01 0.02 0.08"/></geometry>
    </collision></link>
  <joint name="ja" type="revolute"><parent link="plate"/><child link="a"/>
    <origin xyz="0.04 0 0.01"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="2" velocity="1"/></joint>
  <joint name="jb" type="revolute"><parent link="plate"/><child link="b"/>
    <origin xyz="-0.04 0 0.01"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="2" velocity="1"/>
    <mimic joint="ja" multiplier="-0.5" offset="0.1"/></joint>
</robot>
"""

LINKED = """
name = "linked"
urdf = "linked.urdf"

[hand]
root = "plate"
palm = { xyz = [0.0, 0.0, 0.01], rpy = [0.0, 0.0, 0.0] }
finger_length = 0.08
closing_speed = 2.0

[[hand.joints]]
name = "ja"
open = 0.0
closed = 0.8
stiffness = 5.0
limit = 2.0

[[hand.joints]]
name = "jb"
follows = "ja"

[[hand.fingers]]
name = "a"
joints = ["ja"]
pad = "a"

[[hand.fingers]]
name = "b"
joints = ["jb"]
pad = "b"
"""


def _mimic(urdf: Path, joint: str) -> tuple[str, float, float]:
    element = ET.parse(urdf).getroot().find(f"joint[@name='{joint}']/mimic")
    assert element is not None
    return (element.get("joint", ""), float(element.get("multiplier", "1")),
            float(element.get("offset", "0")))


FOLLOWS = 'follows = "panda_finger_joint1"'
DRIVEN = "open = 0.04\nclosed = 0.0\nstiffness = 5000.0\nlimit = 70.0"


def _panda(tmp_path: Path, joint2: str, name: str = "panda-coupled.toml") -> Path:
    path = tmp_path / name
    path.write_text(COUPLED_PANDA.format(joint2=joint2))
    return path


@pytest.fixture
def coupled_panda(tmp_path: Path) -> Path:
    return _panda(tmp_path, FOLLOWS)


@pytest.fixture
def linked(tmp_path: Path) -> Path:
    (tmp_path / "linked.urdf").write_text(LINKED_URDF)
    path = tmp_path / "linked.toml"
    path.write_text(LINKED)
    return path


def test_the_builtin_panda_follows_its_urdfs_mimic() -> None:
    hand = DescribedHand.from_description(describe_robot("panda"))
    followed, multiplier, offset = _mimic(PANDA_URDF, "panda_finger_joint2")
    assert hand.couplings == ((1, hand.joint_names.index(followed), multiplier, offset),)


def test_a_following_joint_takes_the_urdfs_mimic_and_no_drive_of_its_own(
        coupled_panda: Path) -> None:
    followed, multiplier, offset = _mimic(PANDA_URDF, "panda_finger_joint2")
    assert followed == "panda_finger_joint1"
    hand = DescribedHand.from_description(load_description(coupled_panda))
    assert hand.couplings == ((1, 0, multiplier, offset),)
    assert hand.driven_joints == (0,)
    np.testing.assert_array_equal(hand.joint_coupling, [[1.0], [multiplier]])
    assert hand.joint_stiffness_nominal[1] == 0.0 and hand.effort_limits[1] == 0.0
    np.testing.assert_allclose(hand.preshape_angles, [0.04, multiplier * 0.04 + offset])
    np.testing.assert_allclose(hand.target_angles, [0.0, offset])
    # the drive moves both fingers: its inertia is both fingers' (the same mass each)
    independent = DescribedHand.from_description(load_description(
        _panda(coupled_panda.parent, DRIVEN, "independent.toml")))
    assert hand.inertias[0] == pytest.approx(independent.inertias[0] + independent.inertias[1])


def _refused(path: Path, *words: str) -> None:
    with pytest.raises(RobotDescriptionError) as error:
        load_description(path)
    message = str(error.value)
    assert "\n" not in message
    for word in words:
        assert word in message


@pytest.mark.parametrize(("extra", "words"), [
    ('\nratio = -1.0', ("panda_finger_joint2", "-0.04", "outside its limits")),
    ('\nratio = 0.0', ("ratio must not be 0",)),
    ('\nopen = 0.04', ("unknown keys", "open")),
])
def test_a_coupling_that_cannot_hold_is_refused_in_one_line(tmp_path: Path, extra: str,
                                                            words: tuple[str, ...]) -> None:
    _refused(_panda(tmp_path, FOLLOWS + extra, "bad.toml"), *words)


def test_a_coupling_must_follow_a_driven_joint_and_without_a_mimic_give_its_ratio(
        tmp_path: Path) -> None:
    itself = 'follows = "panda_finger_joint2"'
    # no <mimic> of itself, so its ratio is needed; with one, it follows no driven joint
    _refused(_panda(tmp_path, itself, "bad.toml"), "panda_finger_joint2", "ratio")
    _refused(_panda(tmp_path, itself + "\nratio = 1.0", "bad.toml"),
             "follows 'panda_finger_joint2'", "not a driven hand joint")


@contextmanager
def _client() -> Iterator[int]:
    client = p.connect(p.DIRECT)
    p.setPhysicsEngineParameter(fixedTimeStep=1.0 / 240.0, numSolverIterations=50,
                                physicsClientId=client)
    p.setGravity(0.0, 0.0, 0.0, physicsClientId=client)
    try:
        yield client
    finally:
        p.disconnect(client)


def _close_on_fixed_box(spec: DescribedHand, shift: float) -> tuple[np.ndarray, set[int]]:
    """Close the palm-down gripper on a fixed 2 cm box ``shift`` metres along the fingers'
    travel, gravity off; the joint positions and the hand links touching the box."""
    with _client() as client:
        return _closed_on_box(client, spec, shift)


def _closed_on_box(client: int, spec: DescribedHand, shift: float) -> tuple[np.ndarray,
                                                                              set[int]]:
    position, orientation = np.array([0.0, 0.0, 0.5]), np.array([1.0, 0.0, 0.0, 0.0])
    hand = load_hand(client, spec, position, orientation)
    hold_palm(hand, position, orientation)
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.01] * 3, physicsClientId=client)
    box = p.createMultiBody(0.0, shape, -1, [0.0, shift, 0.455], physicsClientId=client)
    law = ClosingLaw(spec)
    for step in range(480):
        law.apply(hand, step / 240.0)
        p.stepSimulation(physicsClientId=client)
    touching = {row[3] for row in p.getContactPoints(hand.body, box, physicsClientId=client)}
    return hand.joint_angles(), touching


def test_coupled_fingers_stop_together_where_independent_ones_do_not(
        tmp_path: Path, coupled_panda: Path) -> None:
    coupled = DescribedHand.from_description(load_description(coupled_panda))
    q, touching = _close_on_fixed_box(coupled, 0.006)
    assert abs(q[0] - q[1]) < 1e-4  # the box stops one finger, so the other stops with it
    assert len(touching) == 1
    independent = load_description(_panda(tmp_path, DRIVEN, "independent.toml"))
    q, touching = _close_on_fixed_box(DescribedHand.from_description(independent), 0.006)
    assert abs(q[0] - q[1]) > 0.005 and len(touching) == 2  # each finger closes to the box


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_linkage_holds_ratio_and_offset_on_air_in_both_engines(linked: Path,
                                                                 engine: str) -> None:
    followed, ratio, offset = _mimic(linked.parent / "linked.urdf", "jb")
    assert (followed, ratio, offset) == ("ja", -0.5, 0.1)
    world = build_world(WorldSpec(ObjectSpec("chips_can"), engine=engine,  # type: ignore[arg-type]
                                  robot=RobotSpec(name=str(linked), mount="free")))
    with world:
        outcome = world.execute(top_grasp_pose(world, gap=0.3))  # far above the can
    q = outcome.joint_angles
    assert outcome.feasible and not outcome.true_contacts
    assert q[0] == pytest.approx(0.8, abs=0.02)  # the drive closed to its closed posture
    assert q[1] == pytest.approx(ratio * q[0] + offset, abs=1e-3)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_coupled_gripper_closes_as_one_drive_in_both_engines(coupled_panda: Path,
                                                               engine: str) -> None:
    spec = WorldSpec(ObjectSpec("mustard_bottle"), engine=engine,  # type: ignore[arg-type]
                     robot=RobotSpec(name=str(coupled_panda), mount="free"))
    world = build_world(spec)
    with world:  # across the bottle's 6 cm, within the 8 cm stroke
        outcome = world.execute(top_grasp_pose(world, gap=0.01))
    q = outcome.joint_angles
    assert outcome.feasible and outcome.true_contacts
    assert abs(q[0] - q[1]) < 3e-4  # held together under the 70 N drive
    # one drive: the hand Jacobian has one column, whose condition number is 1
    jacobian = outcome.hand_jacobian
    assert jacobian is not None and jacobian.shape[1] == 1
    np.testing.assert_allclose(jacobian, outcome.true_jacobian @ [[1.0], [1.0]])
    # in the perturbed world the following finger errs with its drive (one sensor)
    perturbed = build_world(WorldSpec(ObjectSpec("chips_can"), engine=engine,  # type: ignore[arg-type]
                                      robot=RobotSpec(name=str(coupled_panda), mount="free"),
                                      perturbation=PerturbationSpec()))
    with perturbed:
        draw = perturbed.draw(top_grasp_pose(perturbed), attempt=3)
    assert draw.joint_error[0] != 0.0 and draw.joint_error[1] == draw.joint_error[0]
