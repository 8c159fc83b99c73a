"""The benchmarks' --engine: every run's world in the engine asked for, and part of its identity."""

from __future__ import annotations

import json
from dataclasses import asdict

import pytest

import robust_answers
import search_strategies


def test_search_strategies_runs_in_the_engine_asked_for() -> None:
    assert search_strategies.parse_args([]).engine == "pybullet"
    args = search_strategies.parse_args(["--engine", "mujoco"])
    job = search_strategies.Job("lego", "graspbo", 0, 2, 1, "", "p", "s", args.robot,
                                args.engine)
    assert job.config().world.engine == "mujoco"
    assert job.key != search_strategies.Job("lego", "graspbo", 0, 2, 1, "", "p", "s").key


def test_a_run_cached_before_engines_were_recorded_is_pybullet_s(tmp_path) -> None:
    job = search_strategies.Job("lego", "graspbo", 0, 2, 1, "", "p", "s")
    fields = {key: value for key, value in asdict(job).items() if key != "ycb_dir"}
    fields.pop("engine")
    line = {**fields, "y": [0.1], "closure": [False], "simulation": 1.0, "optimizer_s": 0.1,
            "checks": 0.0, "wall": 1.2}
    cache = tmp_path / "runs.jsonl"
    cache.write_text(json.dumps(line) + "\n")
    assert job.key in search_strategies.RunCache(cache).load()


def test_search_strategies_refuses_an_unknown_engine(capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        search_strategies.parse_args(["--engine", "gazebo"])
    assert stop.value.code == 2
    assert "gazebo" in capsys.readouterr().err


def test_robust_answers_names_its_runs_by_engine() -> None:
    job = robust_answers.Job("lego", "graspbo", 0, "", 5, 0, "default", "lift", "free", None)
    mujoco = robust_answers.Job("lego", "graspbo", 0, "", 5, 0, "default", "lift", "free", None,
                                engine="mujoco")
    assert job.name != mujoco.name and mujoco.name.endswith("-mujoco")
