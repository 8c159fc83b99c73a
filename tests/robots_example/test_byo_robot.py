"""The bring-your-own-robot example: examples/robots/wsg50.toml and docs/robots.md."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from graspbo.robots.description import load_description

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "robots" / "wsg50.toml"
DOC = ROOT / "docs" / "robots.md"
TOML_BLOCKS = re.findall(r"^```toml\n(.*?)^```", DOC.read_text(), re.S | re.M)


def graspbo(*args):
    return subprocess.run([sys.executable, "-m", "graspbo", *args], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)


def test_the_example_description_validates():
    robot = load_description(EXAMPLE)
    assert robot.name == "wsg50"
    assert robot.urdf == EXAMPLE.with_suffix(".urdf")
    assert robot.arm is None
    hand = robot.hand
    assert [joint.name for joint in hand.joints] == ["wsg50_left_joint", "wsg50_right_joint"]
    for joint in hand.joints:  # 55 mm stroke per finger, 80 N grip force
        assert (joint.open, joint.closed, joint.limit) == (0.0, 0.055, 80.0)
    assert [finger.pad for finger in hand.fingers] == ["wsg50_left_finger",
                                                       "wsg50_right_finger"]
    assert all(finger.pad_frame is not None for finger in hand.fingers)


def test_the_example_hand_builds():
    from graspbo.robots.hand import DescribedHand

    hand = DescribedHand.from_description(load_description(EXAMPLE))
    assert hand.kinds == ("prismatic", "prismatic")
    assert hand.n_fingers == 2 and hand.pad_frames is not None
    assert hand.urdf.is_file()


def test_the_docs_toml_snippets_parse():
    assert TOML_BLOCKS, "docs/robots.md has no toml blocks"
    for block in TOML_BLOCKS:
        tomllib.loads(block)


def test_the_docs_arm_snippet_mounts_the_example_hand(tmp_path):
    """The [arm] snippet of the docs, appended to the example, is a valid hand-on-arm robot."""
    arm = next(block for block in TOML_BLOCKS if block.startswith("[arm]"))
    text = EXAMPLE.read_text().replace('urdf = "wsg50.urdf"',
                                       f'urdf = "{EXAMPLE.with_suffix(".urdf")}"')
    path = tmp_path / "wsg50_iiwa.toml"
    path.write_text(text + "\n" + arm)
    robot = load_description(path)
    assert robot.arm is not None and (robot.arm.base, robot.arm.tip) == ("lbr_iiwa_link_0",
                                                                         "lbr_iiwa_link_7")
    assert robot.arm.hand_mount is not None


def test_a_broken_description_is_one_line_exit_2(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text(EXAMPLE.read_text()
                    .replace('urdf = "wsg50.urdf"', f'urdf = "{EXAMPLE.with_suffix(".urdf")}"')
                    .replace('name = "wsg50_right_joint"', 'name = "wsg50_rigth_joint"'))
    result = graspbo("robots", "show", str(path))
    assert result.returncode == 2
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "wsg50_rigth_joint" in lines[0], result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_the_example_optimizes_end_to_end(tmp_path):
    store = tmp_path / "byo.db"
    result = graspbo("optimize", "chips_can", "--robot", str(EXAMPLE), "--mode", "free",
                     "--init", "3", "--iterations", "1", "--robustness", "1",
                     "--candidates", "1", "--no-cross-check", "--store", str(store),
                     "--name", "byo", "-q")
    assert result.returncode == 0, result.stderr
    listed = graspbo("runs", "list", "--store", str(store))
    assert listed.returncode == 0, listed.stderr
    assert re.search(r"\bbyo\b.*\bfinished\b.*\b4\b", listed.stdout), listed.stdout
