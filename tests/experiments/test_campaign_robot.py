"""A campaign of another robot: its worlds, its record and its name say so; the CLASH's stay as
campaigns have always stored them, and a robot no world can have is refused before any work."""

from __future__ import annotations

import shutil
import sys

import pytest

from graspbo.cli import main
from graspbo.experiments import CampaignSpec, plan
from graspbo.experiments.campaign import campaign_spec_from_record
from graspbo.experiments.tasks import run_task
from graspbo.experiments.worlds import (
    WorldCache,
    ideal_world,
    perturbed_world,
    world_from_record,
    world_record,
)
from graspbo.robots.catalogue import BUILTIN_DIR
from graspbo.store import RunStore
from graspbo.world import PerturbationSpec

#: A tiny budget: three initial trials and one BO trial, one repetition, the free hand.
TINY = {"preset": "objects", "objects": ("chips_can",), "reps": 1, "n_init": 3,
        "iterations": 1, "mode": "free"}


def test_a_panda_campaign_is_named_and_stored_apart_from_the_default() -> None:
    default = CampaignSpec(**TINY)
    panda = CampaignSpec(**TINY, robot="panda")
    assert default.campaign_name == "objects-3+1-free"
    assert panda.campaign_name == "objects-3+1-free-panda"
    assert panda.record()["robot"] == "panda"
    assert campaign_spec_from_record(panda.record(), objects=("chips_can",)) == panda
    # the record of another robot differs: a stored campaign of one is not resumed as the other
    assert {k: v for k, v in panda.record().items() if k != "robot"} == default.record()
    task = plan(panda)[0]
    assert task.world.robot.name == "panda" and task.config.robot == "panda"
    assert task.config.world.robot == task.world.robot
    assert task.config.extra["world"]["robot"] == "panda"
    assert world_from_record(task.config.extra["world"], task.config.seed) == task.world


def test_the_default_robots_campaign_stores_what_it_always_stored() -> None:
    spec = CampaignSpec(**TINY)
    assert "robot" not in spec.record()
    # a record stored before robots were data resumes as the CLASH's
    assert campaign_spec_from_record(spec.record(), objects=("chips_can",)).robot == "clash"
    task = plan(spec)[0]
    assert task.world.robot.name == "clash" and "robot" not in task.config.extra["world"]
    world = ideal_world("mug", "free", seed=4)
    assert "robot" not in world_record(world)
    assert world_from_record(world_record(world), seed=4) == world


def test_a_perturbed_world_of_another_robot_round_trips_through_its_record() -> None:
    real = perturbed_world("mug", "arm", PerturbationSpec(), "/y", seed=3, robot="panda")
    record = world_record(real)
    assert record["robot"] == "panda" and record["mode"] == "arm"
    assert world_from_record(record) == real


def test_a_description_files_stem_names_the_campaign_and_its_absolute_path_is_stored(
        tmp_path, monkeypatch) -> None:
    path = tmp_path / "my_gripper.toml"
    shutil.copy(BUILTIN_DIR / "panda.toml", path)
    monkeypatch.chdir(tmp_path)
    spec = CampaignSpec(**TINY, robot="my_gripper.toml")  # relative to the working directory
    assert spec.campaign_name == "objects-3+1-free-my_gripper"
    assert spec.record()["robot"] == str(path.resolve())
    monkeypatch.chdir(BUILTIN_DIR)  # the stored campaign resumes from anywhere
    assert campaign_spec_from_record(spec.record(), objects=("chips_can",)) == spec
    task = plan(spec)[0]
    # the world the campaign caches is the one its run's config builds
    assert task.world.robot == task.config.world.robot
    assert task.world.robot.name == str(path.resolve())


@pytest.mark.parametrize(("settings", "words"), [
    ({"robot": "/nonexistent.toml"}, "neither a built-in robot"),
    ({"robot": "pr2-gripper", "mode": "arm"}, "has no arm"),
    ({"robot": "pr2-gripper", "mode": None}, "has no arm"),  # the preset's cells are on the arm
    ({"robot": ""}, "robot must be"),
])
def test_a_robot_no_world_of_the_campaign_can_have_is_refused(settings, words) -> None:
    with pytest.raises(ValueError, match=words):
        CampaignSpec(**{**TINY, **settings})


def test_a_described_robot_is_taken_in_both_engines() -> None:
    for engine in ("pybullet", "mujoco"):
        assert CampaignSpec(**TINY, robot="panda", engine=engine).robot == "panda"


def test_the_cli_refuses_a_missing_robot_file_in_one_line_writing_nothing(
        tmp_path, capfd, monkeypatch) -> None:
    store = tmp_path / "runs.db"
    monkeypatch.setattr(sys, "argv", ["graspbo", "campaign", "objects", "--robot",
                                      "/nonexistent.toml", "--store", str(store)])
    with pytest.raises(SystemExit) as ended:
        main()
    out, err = capfd.readouterr()
    assert ended.value.code == 2, (out, err)
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("graspbo: error:"), err
    assert "/nonexistent.toml" in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_a_tiny_panda_task_builds_its_world_and_runs(tmp_path, ycb_dir) -> None:
    spec = CampaignSpec(**TINY, robot="panda", ycb_dir=ycb_dir)
    (task,) = plan(spec)
    cache = WorldCache()
    try:
        hand = cache.executor(task.world).scene.hand_spec
        # the Franka gripper's two fingers, not the CLASH's three
        assert hand.n_fingers == 2
    finally:
        cache.close()
    store = tmp_path / "runs.db"
    result = run_task(task, str(store))
    (payload,) = result.runs
    assert payload.finished and len(payload.trials) == 3 + 1
    assert result.summary["n_trials"] == 4
    with RunStore(store) as opened:
        stored = opened.get_run(task.run).config
    assert stored["robot"] == "panda"
    assert stored["world"]["robot"] == {"name": "panda", "mount": "free"}
    assert stored["extra"]["world"]["robot"] == "panda"
