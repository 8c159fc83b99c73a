"""Robot descriptions: the built-ins load, and every bad description is refused in one line
that names what is wrong (no physics here)."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET
from pathlib import Path

import pybullet_data
import pytest

from graspbo.robots import (
    DescribedHand,
    RobotDescriptionError,
    builtin_robots,
    describe_robot,
    load_description,
)

DATA = Path(pybullet_data.getDataPath())

#: A valid description of the Panda, written here (not the built-in file); each test below
#: breaks one thing of it.
PANDA = """\
name = "my-panda"
summary = "a test's Panda"
urdf = "pybullet_data:franka_panda/panda.urdf"

[hand]
root = "panda_hand"
palm = { xyz = [0.0, 0.0, 0.0584], rpy = [0.0, 0.0, 0.0] }
finger_length = 0.05

[[hand.joints]]
name = "panda_finger_joint1"
open = 0.04
closed = 0.0
stiffness = 5000.0
limit = 70.0

[[hand.joints]]
name = "panda_finger_joint2"
open = 0.04
closed = 0.0
stiffness = 5000.0
limit = 70.0

[[hand.fingers]]
name = "left"
joints = ["panda_finger_joint1"]
pad = "panda_leftfinger"

[[hand.fingers]]
name = "right"
joints = ["panda_finger_joint2"]
pad = "panda_rightfinger"

[arm]
base = "panda_link0"
tip = "panda_link8"
"""

#: A two-finger hand of a URDF written here: palm, two prismatic fingers.
TINY_URDF = """\
<robot name="tiny">
  <link name="palm"/>
  <link name="left"/>
  <link name="right"/>
  <joint name="left_joint" type="prismatic">
    <parent link="palm"/><child link="left"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="{lower}" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="right_joint" type="prismatic">
    <parent link="palm"/><child link="right"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
</robot>
"""

TINY = """\
urdf = "tiny.urdf"

[hand]
root = "palm"
finger_length = 0.04

[[hand.joints]]
name = "left_joint"
open = 0.04
closed = 0.0
stiffness = 1000.0

[[hand.joints]]
name = "right_joint"
open = 0.04
closed = 0.0
stiffness = 1000.0

[[hand.fingers]]
joints = ["left_joint"]
pad = "left"

[[hand.fingers]]
joints = ["right_joint"]
pad = "right"
"""


def _write(tmp_path: Path, text: str, name: str = "robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _refused(path: Path, *words: str) -> str:
    """The one-line error of loading ``path``, which names every one of ``words``."""
    with pytest.raises(RobotDescriptionError) as refused:
        load_description(path)
    message = str(refused.value)
    assert message.strip(), message
    assert "\n" not in message, message
    for word in words:
        assert word in message, (word, message)
    return message


def _urdf_moving_joints_below(urdf: Path, root: str) -> set[str]:
    """The non-fixed joints of a URDF below a link, read with ElementTree alone."""
    joints = ET.parse(urdf).getroot().findall("joint")
    below, found, grew = {root}, set(), True
    while grew:
        grew = False
        for joint in joints:
            parent = joint.find("parent").get("link")  # type: ignore[union-attr]
            child = joint.find("child").get("link")  # type: ignore[union-attr]
            if parent in below and child not in below:
                below.add(child)
                grew = True
                if joint.get("type") != "fixed":
                    found.add(joint.get("name"))
    return found


# ---------------------------------------------------------------------------- what loads
def test_the_builtin_robots_are_the_three_documented_ones() -> None:
    assert set(builtin_robots()) >= {"clash", "panda", "pr2-gripper"}
    assert list(builtin_robots()) == sorted(builtin_robots())


@pytest.mark.parametrize("robot", builtin_robots())
def test_every_builtin_loads(robot: str) -> None:
    description = describe_robot(robot)
    assert description.name == robot
    assert description.summary
    if description.hand.generated is not None:
        assert description.urdf is None
        return
    assert description.urdf is not None and description.urdf.is_file()
    hand = DescribedHand.from_description(description)
    # Every moving joint below the hand's root link in the URDF (read here with
    # ElementTree) is described, and nothing else.
    assert description.hand.root is not None
    assert set(hand.joint_names) == _urdf_moving_joints_below(description.urdf,
                                                              description.hand.root)
    assert hand.urdf.is_file()
    ET.parse(hand.urdf)  # the hand's URDF part is well-formed XML


def test_builtin_urdfs_are_pybullets_own() -> None:
    assert describe_robot("panda").urdf == (DATA / "franka_panda" / "panda.urdf").resolve()
    assert describe_robot("pr2-gripper").urdf == (DATA / "pr2_gripper.urdf").resolve()
    assert describe_robot("pr2-gripper").arm is None
    arm = describe_robot("clash").arm
    assert arm is not None and arm.urdf == (DATA / "kuka_iiwa" / "model.urdf").resolve()


def test_a_valid_description_written_here_loads(tmp_path: Path) -> None:
    description = load_description(_write(tmp_path, PANDA))
    assert description.name == "my-panda"
    assert [drive.name for drive in description.hand.joints] == ["panda_finger_joint1",
                                                                 "panda_finger_joint2"]
    assert description.arm is not None
    assert (description.arm.base, description.arm.tip) == ("panda_link0", "panda_link8")
    (tmp_path / "tiny.urdf").write_text(TINY_URDF.format(lower="0"))
    tiny = load_description(_write(tmp_path, TINY, "tiny.toml"))
    assert tiny.name == "tiny"  # the file's stem when the description names none
    assert tiny.arm is None
    assert [drive.limit for drive in tiny.hand.joints] == [20.0, 20.0]  # the URDF's effort


def test_a_description_file_by_path_is_described(tmp_path: Path) -> None:
    path = _write(tmp_path, PANDA)
    assert describe_robot(str(path)).name == "my-panda"


def test_a_hand_part_names_the_meshes_of_its_own_install(tmp_path: Path) -> None:
    """The same description files at two places (a virtual environment made again elsewhere)
    give two URDF parts, each naming its own meshes; with the first place gone the second's
    part still names files that exist."""
    descriptions = []
    for place in ("first", "second"):
        shutil.copytree(DATA / "franka_panda", tmp_path / place / "franka_panda")
        text = PANDA.replace("pybullet_data:franka_panda/panda.urdf", "franka_panda/panda.urdf")
        descriptions.append(load_description(_write(tmp_path / place, text)))
    assert (tmp_path / "first" / "robot.toml").read_bytes() == \
        (tmp_path / "second" / "robot.toml").read_bytes()  # the same files, elsewhere
    first = DescribedHand.from_description(descriptions[0]).urdf
    shutil.rmtree(tmp_path / "first")
    second = DescribedHand.from_description(descriptions[1]).urdf
    assert second != first
    meshes = [Path(mesh.get("filename", "")) for mesh in ET.parse(second).iter("mesh")]
    assert meshes
    for mesh in meshes:
        assert mesh.is_file(), mesh
        assert (tmp_path / "second") in mesh.parents, mesh


# ---------------------------------------------------------------------------- what is refused
def test_a_link_the_urdf_lacks(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace('root = "panda_hand"', 'root = "panda_palm"')),
             "panda_palm", "robot.toml")


def test_a_pad_link_the_urdf_lacks(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace('pad = "panda_rightfinger"',
                                            'pad = "panda_rightfingertip"')),
             "panda_rightfingertip")


def test_an_arm_link_the_urdf_lacks(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace('tip = "panda_link8"', 'tip = "panda_link9"')),
             "panda_link9")


def test_a_joint_the_urdf_lacks(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace('name = "panda_finger_joint2"',
                                            'name = "panda_finger_joint3"')),
             "panda_finger_joint3")


def test_an_arm_chain_that_is_not_connected(tmp_path: Path) -> None:
    # panda_link2 hangs below panda_link5's ancestors, not below panda_link5.
    text = PANDA.replace('base = "panda_link0"', 'base = "panda_link5"').replace(
        'tip = "panda_link8"', 'tip = "panda_link2"')
    _refused(_write(tmp_path, text), "panda_link5", "panda_link2")


def test_an_arm_chain_to_a_side_branch_is_not_connected(tmp_path: Path) -> None:
    # The left finger does not hang below the right finger.
    text = PANDA.replace('base = "panda_link0"', 'base = "panda_rightfinger"').replace(
        'tip = "panda_link8"', 'tip = "panda_leftfinger"')
    _refused(_write(tmp_path, text), "panda_rightfinger", "panda_leftfinger")


def test_a_non_numeric_urdf_limit(tmp_path: Path) -> None:
    (tmp_path / "tiny.urdf").write_text(TINY_URDF.format(lower="abc"))
    _refused(_write(tmp_path, TINY, "tiny.toml"), "abc", "left_joint", "lower")


def test_a_non_numeric_description_number(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace("stiffness = 5000.0", 'stiffness = "stiff"', 1)),
             "stiffness", "stiff")


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ('summary = "a test\'s Panda"', 'summary = "a test\'s Panda"\ncolour = "red"', "colour"),
        ("finger_length = 0.05", "finger_length = 0.05\nfingr_length = 0.05", "fingr_length"),
        ("limit = 70.0", "limit = 70.0\nforce = 70.0", "force"),
        ('pad = "panda_leftfinger"', 'pad = "panda_leftfinger"\ntaxel = true', "taxel"),
        ('tip = "panda_link8"', 'tip = "panda_link8"\nmount_z = 0.1', "mount_z"),
    ],
)
def test_an_unknown_key(tmp_path: Path, old: str, new: str, key: str) -> None:
    assert old in PANDA
    _refused(_write(tmp_path, PANDA.replace(old, new, 1)), key)


def test_a_hand_joint_left_undescribed(tmp_path: Path) -> None:
    start = PANDA.index('[[hand.joints]]\nname = "panda_finger_joint2"')
    end = PANDA.index("[[hand.fingers]]")
    text = PANDA[:start] + PANDA[end:]
    text = text.replace('joints = ["panda_finger_joint2"]', 'joints = ["panda_finger_joint1"]')
    _refused(_write(tmp_path, text), "panda_finger_joint2")


def test_a_tiny_hand_joint_left_undescribed(tmp_path: Path) -> None:
    (tmp_path / "tiny.urdf").write_text(TINY_URDF.format(lower="0"))
    start = TINY.index('[[hand.joints]]\nname = "right_joint"')
    end = TINY.index("[[hand.fingers]]")
    text = (TINY[:start] + TINY[end:]).replace(
        '[[hand.fingers]]\njoints = ["right_joint"]\npad = "right"\n', "")
    _refused(_write(tmp_path, text, "tiny.toml"), "right_joint")


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("open = 0.04", "open = 0.05", ("open", "panda_finger_joint1", "0.05")),
        ("closed = 0.0", "closed = -0.01", ("closed", "panda_finger_joint1", "-0.01")),
    ],
)
def test_open_or_closed_outside_the_urdf_limits(tmp_path: Path, old: str, new: str,
                                                words: tuple[str, ...]) -> None:
    # The Panda URDF's finger joints move in [0, 0.04] m.
    _refused(_write(tmp_path, PANDA.replace(old, new, 1)), *words)


def test_a_limit_outside_on_the_second_joint_is_named(tmp_path: Path) -> None:
    at = PANDA.index('name = "panda_finger_joint2"')
    text = PANDA[:at] + PANDA[at:].replace("open = 0.04", "open = 0.1", 1)
    _refused(_write(tmp_path, text), "panda_finger_joint2", "open")


def test_a_urdf_that_is_missing(tmp_path: Path) -> None:
    _refused(_write(tmp_path, PANDA.replace("franka_panda/panda.urdf",
                                            "franka_panda/no_panda.urdf")), "no_panda.urdf")


def test_a_file_that_is_not_toml(tmp_path: Path) -> None:
    _refused(_write(tmp_path, "[hand\nroot = "), "robot.toml")


def test_a_file_that_does_not_exist(tmp_path: Path) -> None:
    _refused(tmp_path / "absent.toml", "absent.toml")


def test_an_unknown_robot_name_names_the_builtins() -> None:
    with pytest.raises(RobotDescriptionError) as refused:
        describe_robot("no-such-robot")
    message = str(refused.value)
    assert "\n" not in message
    assert "no-such-robot" in message
    for robot in ("clash", "panda", "pr2-gripper"):
        assert robot in message


def test_the_arm_s_ik_tolerances_reach_its_arm_spec_and_must_be_positive(tmp_path: Path) -> None:
    from graspbo.sim.robot_parts import robot_arm

    text = PANDA.replace('tip = "panda_link8"',
                         'tip = "panda_link8"\nposition_tolerance = 0.0004\n'
                         'angle_tolerance = 0.01')
    arm = robot_arm(load_description(_write(tmp_path, text)))
    assert (arm.position_tolerance, arm.angle_tolerance) == (0.0004, 0.01)
    _refused(_write(tmp_path, text.replace("position_tolerance = 0.0004",
                                           "position_tolerance = -1"), "bad.toml"),
             "position_tolerance", "positive")
