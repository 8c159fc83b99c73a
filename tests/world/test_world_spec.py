"""World specs: validated, JSON round trips, and the one factory that builds them."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from graspbo.experiments.worlds import (
    WorldCache,
    ideal_world,
    perturbed_world,
    world_from_record,
    world_record,
)
from graspbo.optimize import OptimizeConfig
from graspbo.sim.executor import SimExecutor
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.world import ObjectSpec, PerturbationSpec, RobotSpec, WorldSpec, build_world

SRC = Path(__file__).resolve().parents[2] / "src" / "graspbo"


def test_a_world_spec_round_trips_through_json():
    spec = WorldSpec(ObjectSpec("mug", scale=0.5, placement=(0.1, -0.2, 0.3), ycb_dir="/y"),
                     RobotSpec(mount="arm"), sensing="tactile", taxel_noise=0.02,
                     perturbation=PerturbationSpec(position_error=0.002), seed=7)
    again = WorldSpec.from_dict(json.loads(json.dumps(spec.as_dict())))
    assert again == spec and again.key == spec.key
    assert WorldSpec.from_dict(WorldSpec(ObjectSpec("lego")).as_dict()).perturbation is None


def test_a_rest_pose_round_trips_normalized_and_a_placed_worlds_key_is_unchanged():
    spec = WorldSpec(ObjectSpec("mug", rest=(0.01, -0.02, 0.05, 0.0, 0.0, 2.0, 2.0)))
    assert spec.object.rest is not None
    assert np.isclose(np.linalg.norm(spec.object.rest[3:]), 1.0)
    assert np.allclose(spec.object.rest[3:], [0.0, 0.0, 2 ** -0.5, 2 ** -0.5])
    again = WorldSpec.from_dict(json.loads(json.dumps(spec.as_dict())))
    assert again == spec and again.key == spec.key
    placed = WorldSpec(ObjectSpec("mug"))
    assert "rest" not in placed.as_dict()["object"]
    assert placed.key != spec.key


@pytest.mark.parametrize(("make", "words"), [
    (lambda: ObjectSpec("mug", rest=(0.0, 0.0, 0.0, 0.0, 0.0, 1.0)), "seven"),  # type: ignore[arg-type]
    (lambda: ObjectSpec("mug", rest=(0.0,) * 7), "quaternion"),
    (lambda: ObjectSpec(""), "catalogue name"),
    (lambda: ObjectSpec("mug", scale=0.0), "scale"),
    (lambda: ObjectSpec("mug", placement=(0.0, float("nan"), 0.0)), "x,y,yaw"),
    (lambda: RobotSpec(mount="flying"), "mode"),  # type: ignore[arg-type]
    (lambda: RobotSpec(name="claw"), "robot"),
    (lambda: WorldSpec(ObjectSpec("mug"), engine="ode"), "engine"),  # type: ignore[arg-type]
    (lambda: WorldSpec(ObjectSpec("mug"), taxel_noise=-1.0), "taxel noise"),
    (lambda: WorldSpec(ObjectSpec("mug"), seed=-1), "seed"),
    (lambda: WorldSpec.from_dict({"robot": {}}), "not a world spec"),
])
def test_a_bad_spec_is_refused_naming_what_is_wrong(make, words):
    with pytest.raises(ValueError, match=words):
        make()


def test_an_optimization_stores_its_world_and_reads_its_config_back():
    config = OptimizeConfig(object="lego", mode="free", seed=4, scale=2.0,
                            object_pose=(0.05, 0.0, 0.1), sensing="tactile")
    world = config.world
    assert world == WorldSpec(ObjectSpec("lego", scale=2.0, placement=(0.05, 0.0, 0.1)),
                              RobotSpec(mount="free"), sensing="tactile", seed=4)
    stored = json.loads(json.dumps(config.stored()))
    assert stored["kind"] == "optimize" and WorldSpec.from_dict(stored["world"]) == world
    assert OptimizeConfig.from_dict(stored) == config


def test_a_campaigns_world_record_is_the_flat_one_it_always_stored():
    perturbation = PerturbationSpec(friction_scale=(0.4, 0.9))
    real = perturbed_world("mug", "arm", perturbation, "/y", seed=3)
    assert world_record(real) == {"kind": "perturbed", "object": "mug", "mode": "arm",
                                  "sensing": "tactile", "ycb_dir": "/y", "seed": 3,
                                  "perturbation": perturbation.as_dict()}
    assert world_from_record(world_record(real)) == real
    assert real.taxel_noise == perturbation.taxel_noise
    ideal = ideal_world("mug", "free", "ideal", None, seed=9)
    assert world_record(ideal)["seed"] == 0  # an ideal world's seed is the optimization's
    assert world_from_record(world_record(ideal), seed=9) == ideal


def test_build_world_gives_the_simulators_world_of_the_spec():
    spec = WorldSpec(ObjectSpec("lego", placement=(0.02, -0.01, 0.0)), seed=2)
    with build_world(spec) as built, SimExecutor.build("lego", "free", seed=2,
                                                         object_xy=(0.02, -0.01)) as direct:
        assert isinstance(built, SimExecutor)
        for ours, theirs in zip(built.object_bounds, direct.object_bounds, strict=True):
            np.testing.assert_allclose(ours, theirs, atol=1e-12)
        np.testing.assert_allclose(built.object_center, direct.object_center, atol=1e-12)


def test_a_perturbed_spec_builds_a_perturbed_world_with_its_noise_and_seed():
    perturbation = PerturbationSpec(taxel_noise=0.03)
    with build_world(perturbed_world("lego", "free", perturbation, seed=5)) as world:
        assert isinstance(world, PerturbedExecutor)
        assert world.spec == perturbation and world.seed == 5
        assert world.base.sensing == "tactile"
        assert world.base.tactile.spec.noise_std == pytest.approx(0.03)


def test_the_cache_shares_an_ideal_scene_between_seeds():
    cache = WorldCache()
    try:
        one = cache.executor(ideal_world("lego", "free", seed=1))
        two = cache.executor(ideal_world("lego", "free", seed=2))
        assert isinstance(one, SimExecutor) and isinstance(two, SimExecutor)
        assert one.scene is two.scene and one is not two
    finally:
        cache.close()


def test_no_module_builds_a_simulated_world_but_the_factory():
    """The simulator's constructors appear in src only where they are defined and in
    graspbo.world; every other module goes through build_world."""
    constructors = re.compile(r"SimExecutor\.build\(|PerturbedExecutor\(|SimExecutor\(")
    allowed = {SRC / "world" / "build.py", SRC / "sim" / "executor.py",
               SRC / "sim" / "perturbed.py"}
    offenders = [str(path.relative_to(SRC)) for path in SRC.rglob("*.py")
                 if path not in allowed and constructors.search(path.read_text())]
    assert offenders == []


def test_a_robot_file_is_kept_by_its_absolute_path(tmp_path, monkeypatch) -> None:
    import shutil
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "robots"
    for name in ("wsg50.toml", "wsg50.urdf"):
        shutil.copy(example / name, tmp_path / name)
    monkeypatch.chdir(tmp_path)
    relative = RobotSpec(name="wsg50.toml")
    assert relative.name == str(tmp_path.resolve() / "wsg50.toml")
    assert relative == RobotSpec(name=str(tmp_path / "wsg50.toml"))
    assert RobotSpec(name="panda").name == "panda"
