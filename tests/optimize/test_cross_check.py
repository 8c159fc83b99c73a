"""The answer checked in the other engine's perturbed world, and a MuJoCo run's check made in
MuJoCo's own perturbed world."""

from __future__ import annotations

import math

from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.objective.frames import pose_from_dict
from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.cross_check import CrossCheck, cross_check, cross_check_attempts
from graspbo.optimize.other_engine import other_world, rest_moved
from graspbo.optimize.robustness import check_world, perturbed_world
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.world import PerturbationSpec


def test_the_other_world_of_an_arm_run_is_mujocos_perturbed_arm():
    arm = OptimizeConfig(object="lego", mode="arm", seed=3).world
    spec, words = other_world(arm)
    assert spec.engine == "mujoco" and spec.robot == arm.robot
    assert spec.object == arm.object and spec.seed == arm.seed
    assert spec.perturbation == PerturbationSpec()
    assert words == "arm, perturbed world"
    back, words = other_world(spec)
    assert back.engine == "pybullet" and back.robot.mount == "arm"
    assert back.perturbation == PerturbationSpec() and words == "perturbed world"
    free, words = other_world(OptimizeConfig(object="lego", mode="free").world)
    assert free.engine == "mujoco" and free.robot.mount == "free"
    assert words == "free hand, perturbed world"


def test_the_other_world_starts_the_object_where_the_runs_came_to_rest():
    world = OptimizeConfig(object="lego", mode="free", seed=2).world
    rest = (0.01, 0.02, 0.03, 0.0, 0.0, 0.0, 1.0)
    spec, _ = other_world(world, rest)
    assert spec.object.rest == rest and spec.engine == "mujoco"
    assert spec.object.source == world.object.source
    assert other_world(world)[0].object.rest is None


def test_a_rest_the_other_engine_does_not_keep_is_told_by_how_much():
    turned = (0.0, 0.0, math.sin(math.radians(6.0)), math.cos(math.radians(6.0)))
    rest = (0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 1.0)
    assert rest_moved(rest, (0.001, 0.0, 0.021, 0.0, 0.0, 0.0, 1.0)) is None
    assert rest_moved(rest, (0.0, 0.0, 0.02, *turned)) == "12 degrees turned, 0 mm"
    assert rest_moved(rest, (0.0, 0.04, 0.02, 0.0, 0.0, 0.0, -1.0)) == "0 degrees turned, 40 mm"


def test_the_cross_check_lifts_past_the_robustness_checks_attempts():
    assert cross_check_attempts(OptimizeConfig(object="lego")) == range(6, 11)
    assert cross_check_attempts(OptimizeConfig(object="lego", robustness_attempts=3)) == (
        range(4, 7))
    assert cross_check_attempts(OptimizeConfig(object="lego", robustness_attempts=0)) == (
        range(1, 6))


def test_the_reports_line_says_where_how_often_and_how_sure():
    assert CrossCheck("mujoco", "perturbed world", 5, 5, None, [], 0.1).text() == (
        "lifts 5 of 5 in MuJoCo (perturbed world): lift rate 48-100 % at 95 %")
    assert CrossCheck("mujoco", "perturbed world", 4, 5, None, ["dropped"], 0.1).text() == (
        "lifts 4 of 5 in MuJoCo (perturbed world): lift rate 28-99 % at 95 %; dropped 1")
    # the attempts the robot could not be brought to apart from the grasps that failed
    assert CrossCheck("mujoco", "arm", 2, 5, None, ["no_ik", "dropped", "no_ik"], 0.1).text() == (
        "lifts 2 of 5 in MuJoCo (arm): lift rate 5-85 % at 95 %; 2 not reached (no_ik 2); "
        "dropped 1")
    assert CrossCheck("pybullet", "perturbed world", None, 5, "no such mesh", [], 0.1).text() == (
        "not made in PyBullet (perturbed world): no such mesh")
    check = CrossCheck("mujoco", "perturbed world", 3, 5, None, ["dropped", "dropped"], 0.2)
    assert CrossCheck(**check.as_dict()) == check
    carried = CrossCheck("mujoco", "perturbed world", 4, 5, None, ["slipped"], 0.1, "transport")
    assert carried.text() == (
        "carried 4 of 5 in MuJoCo (perturbed world): carry rate 28-99 % at 95 %; slipped 1")
    assert CrossCheck(**carried.as_dict()) == carried
    stored_before = {key: value for key, value in check.as_dict().items() if key != "test"}
    assert CrossCheck(**stored_before).test == "lift"  # a summary written before carries


def test_a_top_grasp_is_lifted_in_the_other_engines_perturbed_world():
    config = OptimizeConfig(object="lego", mode="free")
    with GraspProblem(config) as problem:
        pose = top_grasp_pose(problem.executor, gap=0.073, roll=1.5708)
        here = problem.executor.lift(pose)
    there = cross_check(config, pose)
    assert there.engine == "mujoco" and there.world == "free hand, perturbed world"
    assert there.lifts is not None and there.attempts == config.robustness_attempts
    assert len(there.failures) == there.attempts - there.lifts
    assert here.success  # the pose lifts where it was made; the other engine says its own
    assert there.seconds > 0.0


def test_a_world_the_other_engine_cannot_build_is_not_a_failed_grasp(tmp_path):
    config = OptimizeConfig(object="lego", mode="free", engine="mujoco")
    missing = OptimizeConfig(object=str(tmp_path / "gone.obj"), mode="free")
    with GraspProblem(config) as problem:
        pose = top_grasp_pose(problem.executor, gap=0.073)
    result = cross_check(missing, pose)
    assert result.lifts is None and result.reason


def test_a_mujoco_runs_check_lifts_in_mujocos_perturbed_world():
    config = OptimizeConfig(object="lego", mode="free", engine="mujoco", seed=4)
    with GraspProblem(config) as problem:
        spec = check_world(problem)
        assert spec is not None and spec.engine == "mujoco"
        assert spec.perturbation == PerturbationSpec() and spec.seed == 4
        world, words = perturbed_world(problem)
        assert isinstance(world, PerturbedExecutor)
        assert isinstance(world.base, MujocoExecutor) and world.base is problem.executor
        assert "friction x0.5-1" in words


def test_a_default_runs_check_lifts_its_candidates_in_both_engines(tmp_path):
    from graspbo.optimize import run_and_check
    from graspbo.optimize.answer import run_answer
    from graspbo.store import RunStore

    config = OptimizeConfig(object="chips_can", mode="free", n_init=8, iterations=0, seed=2,
                            robustness_candidates=2, robustness_attempts=2,
                            robustness_extension=0)
    with RunStore(tmp_path / "runs.db") as store, GraspProblem(config) as problem:
        checked = run_and_check(problem, store, "r")
        attempts = store.trials("r/robustness")
        answer = run_answer(store, "r")
    report = checked.report
    assert report is not None and report.candidates, "no force-closure grasp to check"
    assert report.other_engine == "mujoco" and report.other_world == "free hand, perturbed world"
    engines = [t.components.get("engine") for t in attempts]
    assert engines.count("mujoco") == engines.count(None) == 2 * len(report.candidates)
    for candidate in report.candidates:  # what the store holds is what the report counts
        there = [t.y for t in attempts if t.components.get("engine") == "mujoco"
                 and t.components["trial"] == candidate.trial]
        assert candidate.other_lifts == sum(y > 0 for y in there)
    assert report.answer is not None and report.answer.rank == max(c.rank for c in
                                                                   report.candidates)
    assert answer.trial.index == report.answer.trial and answer.other_engine == "mujoco"


def test_a_transport_checks_candidates_are_carried_in_both_engines(tmp_path):
    from graspbo.optimize import run_and_check
    from graspbo.store import RunStore

    config = OptimizeConfig(object="chips_can", mode="free", n_init=8, iterations=0, seed=2,
                            robustness_candidates=1, robustness_attempts=2,
                            robustness_extension=0, check_test="transport")
    with RunStore(tmp_path / "runs.db") as store, GraspProblem(config) as problem:
        checked = run_and_check(problem, store, "r")
        attempts = store.trials("r/robustness")
    report = checked.report
    assert report is not None and report.candidates, "no force-closure grasp to check"
    assert report.test == "transport" and report.other_engine == "mujoco"
    there = [t for t in attempts if t.components.get("engine") == "mujoco"]
    assert len(there) == 2 and all("carry_slip" in t.components for t in there)  # transports
    assert report.candidates[0].other_lifts == sum(t.y > 0 for t in there)
    assert report.candidates[0].held is not None  # the run engine's lifts counted too
    trial = next(t for t in checked.result.trials if t.index == report.candidates[0].trial)
    again = cross_check(config, pose_from_dict(trial.pose))
    assert again.test == "transport" and again.attempts == 2
    assert again.text().startswith(f"carried {again.lifts} of 2 in MuJoCo")
