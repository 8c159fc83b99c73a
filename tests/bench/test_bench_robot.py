"""``--robot`` of the benchmarks: search strategies, the simulation timings and the cross-engine
transfer take the robot into their configs and worlds, and refuse a bad one in one line."""

from __future__ import annotations

import argparse
import importlib.util
import json
import shutil
import sys
import types
from dataclasses import asdict
from pathlib import Path

import pytest

import cross_engine
import search_strategies
from graspbo.robots.catalogue import BUILTIN_DIR
from graspbo.world import RobotSpec

BENCH = Path(search_strategies.__file__).resolve().parent


def _bench_sim() -> types.ModuleType:
    """``bench/sim.py`` under a name of its own (``sim`` is a package name too)."""
    spec = importlib.util.spec_from_file_location("bench_sim", BENCH / "sim.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_sim", module)
    spec.loader.exec_module(module)
    return module


bench_sim = _bench_sim()


def _refusal(capsys, parse, argv: list[str]) -> str:
    """The one error line a parser printed refusing ``argv`` (exit 2)."""
    with pytest.raises(SystemExit) as ended:
        parse(argv)
    assert ended.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and ": error: " in err[-1]
    assert not any(": error: " in line for line in err[:-1])  # the usage, then one line
    return err[-1]


# --- search strategies ------------------------------------------------------------------------


def test_search_strategies_default_to_the_clash_and_take_a_builtin_robot() -> None:
    assert search_strategies.parse_args([]).robot == "clash"
    assert search_strategies.parse_args(["--robot", "panda"]).robot == "panda"


@pytest.mark.parametrize(("robot", "words"), [
    ("/nonexistent.toml", "neither a built-in robot"),
    ("pr2-gripper", "has no arm"),  # every run of this benchmark is on the arm
])
def test_search_strategies_refuse_a_bad_robot_in_one_line(capsys, robot, words) -> None:
    line = _refusal(capsys, search_strategies.parse_args, ["--robot", robot])
    assert words in line and robot in line


def test_search_strategies_key_a_description_file_by_its_absolute_path(tmp_path,
                                                                       monkeypatch) -> None:
    shutil.copy(BUILTIN_DIR / "panda.toml", tmp_path / "gripper.toml")
    monkeypatch.chdir(tmp_path)
    args = search_strategies.parse_args(["--robot", "gripper.toml"])
    assert args.robot == str((tmp_path / "gripper.toml").resolve())


def test_a_jobs_robot_is_in_its_config_and_its_cache_key(tmp_path) -> None:
    default = search_strategies.Job("ycb_mug", "graspbo", 0, 2, 1, "", "problem", "search")
    panda = search_strategies.Job("ycb_mug", "graspbo", 0, 2, 1, "", "problem", "search",
                                  robot="panda")
    assert default.config().world.robot == RobotSpec(name="clash", mount="arm")
    assert panda.config().robot == "panda"
    assert panda.config().world.robot == RobotSpec(name="panda", mount="arm")
    assert panda.config("sobol", "paper").world.robot.name == "panda"
    assert panda.key != default.key
    # a run of the CLASH cached before robots were recorded is still the CLASH's, not Panda's
    cache = search_strategies.RunCache(tmp_path / "runs.jsonl")
    old = {"object": "ycb_mug", "strategy": "graspbo", "seed": 0, "n_init": 2,
           "iterations": 1, "problem": "problem", "y": [0.4, 0.6, 0.1],
           "closure": [False, True, False], "simulation": 1.0, "optimizer_s": 0.5,
           "checks": 0.1, "wall": 2.0, "search": "search"}
    cache.path.write_text(json.dumps(old) + "\n")
    loaded = cache.load()
    assert default.key in loaded and panda.key not in loaded
    # a run of Panda is cached under Panda's key
    run = search_strategies.BenchRun(**{**search_strategies._identity(panda),
                                        **{k: v for k, v in old.items()
                                           if k not in asdict(panda)}})
    assert run.robot == "panda"
    cache.append(run)
    assert panda.key in cache.load()


# --- the simulation timings -------------------------------------------------------------------


def test_sim_refuses_an_unknown_robot_in_one_line(capsys) -> None:
    line = _refusal(capsys, bench_sim.parse_args, ["--robot", "/nonexistent.toml"])
    assert "neither a built-in robot" in line
    assert bench_sim.parse_args([]).robot == "clash"
    assert bench_sim.parse_args(["--robot", "pr2-gripper"]).robot == "pr2-gripper"  # free rows


class Built(Exception):
    """A row asked for a world (the stand-in builds none)."""


def test_sim_leaves_out_the_arms_rows_of_a_robot_without_an_arm(monkeypatch) -> None:
    mounts = []

    def no_build(spec):
        mounts.append(spec.robot.mount)
        raise Built

    monkeypatch.setattr(bench_sim, "build_world", no_build)
    args = argparse.Namespace(robot="pr2-gripper", ycb_dir="", evaluations=1, lifts=1)
    left_out = 0
    for row in bench_sim.ROWS:
        try:
            left_out += row(args) is None
        except Built:
            pass
    # the five free-hand rows ask for their worlds; the capability map and the two arm rows
    # are left out without building anything
    assert mounts == ["free"] * 5 and left_out == 3 == len(bench_sim.ROWS) - 5


def test_sim_builds_its_free_hand_worlds_with_the_robot(monkeypatch, ycb_dir) -> None:
    built = []
    real = bench_sim.build_world

    def recording(spec):
        built.append(spec)
        return real(spec)

    monkeypatch.setattr(bench_sim, "build_world", recording)
    args = argparse.Namespace(robot="panda", ycb_dir=ycb_dir, evaluations=1, lifts=1)
    row = bench_sim.ROWS[0](args)  # the chips can, free hand
    assert row is not None and row["case"].startswith("free hand")
    assert [spec.robot for spec in built] == [RobotSpec(name="panda", mount="free")]


# --- the cross-engine transfer ----------------------------------------------------------------


def test_cross_engine_refuses_a_bad_robot_in_one_line(capsys) -> None:
    line = _refusal(capsys, cross_engine.parse_args, ["--robot", "/nonexistent.toml"])
    assert "neither a built-in robot" in line
    line = _refusal(capsys, cross_engine.parse_args, ["--robot", "pr2-gripper", "--mode",
                                                      "arm"])
    assert "has no arm" in line


def test_cross_engine_takes_a_described_robot_both_engines_build() -> None:
    assert cross_engine.parse_args([]).robot == "clash"
    assert cross_engine.parse_args(["--robot", "panda"]).robot == "panda"


def test_cross_engine_takes_any_object_and_defaults_to_the_five() -> None:
    assert cross_engine.parse_args([]).objects == list(cross_engine.OBJECTS)
    objects = ["ycb_mug", "/data/duck_vhacd.urdf"]
    assert cross_engine.parse_args(["--objects", *objects]).objects == objects


def test_cross_engine_runs_and_lifts_with_the_robot(tmp_path, monkeypatch) -> None:
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"answer": {}, "answer_pose": {}}))
    commands = []

    def run(command, **_kwargs):
        commands.append(command)
        return types.SimpleNamespace(stdout=f"summary: {summary}\n")

    monkeypatch.setattr(cross_engine.subprocess, "run", run)
    cross_engine.optimize("ycb_mug", "pybullet", 3, tmp_path / "runs.db", None, "free",
                          "panda")
    (command,) = commands
    assert command[command.index("--robot") + 1] == "panda"

    built = []
    rest = (0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 1.0)

    class Stop(Exception):
        pass

    class RunWorld:
        object_rest = rest

        def close(self) -> None:
            pass

    def build(spec):
        built.append(spec)
        if len(built) == 1:
            return RunWorld()
        raise Stop

    monkeypatch.setattr(cross_engine, "build_world", build)
    with pytest.raises(Stop):
        cross_engine.transfer("ycb_mug", "pybullet", 3, {}, 1, None, "free", "panda")
    found_in, lifted_in = built
    assert found_in.engine == "mujoco" and found_in.perturbation is None
    assert lifted_in.robot == RobotSpec(name="panda", mount="free")
    assert lifted_in.engine == "pybullet" and lifted_in.perturbation is not None
    assert lifted_in.object.rest == rest and lifted_in.seed == 3
