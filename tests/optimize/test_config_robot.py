"""A run stores its robot so that it resumes from anywhere: a built-in's name, a file's
absolute path."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from graspbo.optimize import OptimizeConfig
from graspbo.robots import RobotDescriptionError
from graspbo.robots.catalogue import BUILTIN_DIR

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "robots"


def test_a_builtin_robot_is_stored_by_name() -> None:
    assert OptimizeConfig(object="lego", mode="free", robot="panda").robot == "panda"
    assert OptimizeConfig(object="lego", mode="free").robot == "clash"


def test_a_description_file_is_stored_by_absolute_path_from_any_directory(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for name in ("wsg50.toml", "wsg50.urdf"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    relative = OptimizeConfig(object="lego", mode="free", robot="wsg50.toml")
    assert relative.robot == str(tmp_path.resolve() / "wsg50.toml")
    monkeypatch.chdir(BUILTIN_DIR)  # elsewhere: the stored path still names the same file
    again = OptimizeConfig.from_dict(relative.stored())
    assert again.robot == relative.robot
    assert not relative.problem_differences(again)


def test_an_unknown_robot_is_refused_in_one_line() -> None:
    with pytest.raises(RobotDescriptionError) as error:
        OptimizeConfig(object="lego", mode="free", robot="no-such-robot")
    assert "\n" not in str(error.value) and "no-such-robot" in str(error.value)
