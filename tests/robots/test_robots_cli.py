"""``graspbo robots list|show`` and ``graspbo optimize --robot``: what they say of the
built-in robots (checked against the URDFs themselves), and a bad description is one line on
stderr, exit code 2, nothing written."""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pybullet_data
import pytest

from graspbo.cli import main
from graspbo.robots.catalogue import BUILTIN_DIR

DATA = Path(pybullet_data.getDataPath())

BAD_DESCRIPTION = """\
urdf = "pybullet_data:franka_panda/panda.urdf"

[hand]
root = "panda_palm"
finger_length = 0.05
"""


def graspbo(capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
            *args: str) -> tuple[int, str, str]:
    """Run ``graspbo ARGS`` in this process: exit code, stdout, stderr."""
    monkeypatch.setattr(sys, "argv", ["graspbo", *args])
    monkeypatch.setenv("COLUMNS", "120")
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    return int(ended.value.code or 0), out, err


def one_line_error(code: int, out: str, err: str, *words: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert lines[0].startswith("graspbo: error:"), err
    assert "Traceback" not in err
    assert out == ""
    for word in words:
        assert word in lines[0], (word, err)
    return lines[0]


def listing(root: Path) -> list[str]:
    return sorted(str(path.relative_to(root)) for path in root.rglob("*"))


def _urdf_joint_types(urdf: Path) -> dict[str, str]:
    return {joint.get("name", ""): joint.get("type", "")
            for joint in ET.parse(urdf).getroot().findall("joint")}


@pytest.fixture
def bad_description(tmp_path: Path) -> Path:
    path = tmp_path / "bad.toml"
    path.write_text(BAD_DESCRIPTION)
    return path


# ---------------------------------------------------------------------------- robots list / show
def test_robots_list_json_names_the_builtins(capfd, monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "list", "--format", "json")
    assert code == 0, err
    records = json.loads(out)
    names = [record["name"] for record in records]
    assert {"clash", "panda", "pr2-gripper"} <= set(names)
    by_name = {record["name"]: record for record in records}
    assert "arm" in by_name["panda"]["modes"] and "free" in by_name["panda"]["modes"]
    assert by_name["pr2-gripper"]["modes"] == ["free"]  # its description has no [arm]


def test_robots_list_table_names_the_builtins(capfd, monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "list")
    assert code == 0, err
    for robot in ("clash", "panda", "pr2-gripper"):
        assert robot in out


def test_robots_show_panda_json_has_two_prismatic_fingers(capfd, monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", "panda", "--format", "json")
    assert code == 0, err
    record = json.loads(out)
    assert record["name"] == "panda"
    joints = {joint["name"]: joint for joint in record["hand"]["joints"]}
    assert set(joints) == {"panda_finger_joint1", "panda_finger_joint2"}
    # The URDF itself says the finger joints are prismatic.
    types = _urdf_joint_types(DATA / "franka_panda" / "panda.urdf")
    for name, joint in joints.items():
        assert types[name] == "prismatic"
        assert joint["kind"] == "prismatic"
    assert [finger["joints"] for finger in record["hand"]["fingers"]] == [
        ["panda_finger_joint1"], ["panda_finger_joint2"]]
    assert record["arm"]["base"] == "panda_link0"


def test_robots_show_pr2_gripper_json_has_revolute_fingers(capfd, monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", "pr2-gripper", "--format",
                             "json")
    assert code == 0, err
    record = json.loads(out)
    types = _urdf_joint_types(DATA / "pr2_gripper.urdf")
    kinds = {joint["name"]: joint["kind"] for joint in record["hand"]["joints"]}
    assert kinds == {name: types[name] for name in kinds}
    assert set(kinds.values()) == {"revolute"}
    assert record["arm"] is None


def test_robots_show_a_description_file(capfd, monkeypatch, tmp_path: Path) -> None:
    copy = tmp_path / "mine.toml"
    copy.write_text((BUILTIN_DIR / "panda.toml").read_text().replace('name = "panda"',
                                                                  'name = "mine"'))
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", str(copy), "--format",
                             "json")
    assert code == 0, err
    assert json.loads(out)["name"] == "mine"


def test_robots_show_a_bad_description_is_one_line_exit_2(capfd, monkeypatch,
                                                         bad_description: Path) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", str(bad_description))
    one_line_error(code, out, err, "panda_palm")


def test_robots_show_a_bad_description_as_json_is_one_line_exit_2(
        capfd, monkeypatch, bad_description: Path) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", str(bad_description),
                             "--format", "json")
    one_line_error(code, out, err, "panda_palm")


def test_robots_show_an_unknown_robot_is_one_line_exit_2(capfd, monkeypatch) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show", "no-such-robot")
    one_line_error(code, out, err, "no-such-robot")


def test_robots_show_a_missing_file_is_one_line_exit_2(capfd, monkeypatch,
                                                      tmp_path: Path) -> None:
    code, out, err = graspbo(capfd, monkeypatch, "robots", "show",
                             str(tmp_path / "absent.toml"))
    one_line_error(code, out, err, "absent.toml")


# ---------------------------------------------------------------------------- optimize --robot
def _optimize_refuses(capfd, monkeypatch, tmp_path: Path, robot: str, mode: str,
                      *words: str) -> None:
    store = tmp_path / "stores" / "runs.db"
    before = listing(tmp_path)
    code, out, err = graspbo(capfd, monkeypatch, "optimize", "lego", "--robot", robot,
                             "--mode", mode, "--init", "2", "--iterations", "0", "--no-lift",
                             "--no-cross-check", "-q", "--store", str(store))
    one_line_error(code, out, err, *words)
    assert not store.exists()
    assert listing(tmp_path) == before  # nothing written, not even the store's folder


def test_optimize_with_a_bad_description_writes_nothing(capfd, monkeypatch, tmp_path: Path,
                                                        bad_description: Path) -> None:
    _optimize_refuses(capfd, monkeypatch, tmp_path, str(bad_description), "free",
                      "panda_palm")


def test_optimize_with_a_missing_description_writes_nothing(capfd, monkeypatch,
                                                            tmp_path: Path) -> None:
    _optimize_refuses(capfd, monkeypatch, tmp_path, "/bad.toml", "free", "/bad.toml")


def test_optimize_an_armless_robot_on_the_arm_writes_nothing(capfd, monkeypatch,
                                                             tmp_path: Path) -> None:
    _optimize_refuses(capfd, monkeypatch, tmp_path, "pr2-gripper", "arm", "pr2-gripper")
