"""The answer checked in the other engine, and a MuJoCo run's check made in PyBullet's
perturbed world."""

from __future__ import annotations

from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.cross_check import CrossCheck, cross_check, other_world
from graspbo.optimize.robustness import check_world, perturbed_world
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.world import PerturbationSpec


def test_the_other_world_of_an_arm_run_is_mujocos_free_hand_at_the_palm_pose():
    arm = OptimizeConfig(object="lego", mode="arm", seed=3).world
    spec, words = other_world(arm)
    assert spec.engine == "mujoco" and spec.robot.mount == "free"
    assert spec.object == arm.object and spec.seed == arm.seed and spec.perturbation is None
    assert words == "free hand at the same palm pose, nominal world"
    back, words = other_world(spec)
    assert back.engine == "pybullet" and back.robot.mount == "free"
    assert words == "nominal world"


def test_the_reports_line_says_where_and_what():
    assert CrossCheck("mujoco", "nominal world", True, None, 0.1).text() == (
        "lifts in MuJoCo (nominal world)")
    assert CrossCheck("mujoco", "nominal world", False, "dropped", 0.1).text() == (
        "drops in MuJoCo (nominal world): dropped")
    assert CrossCheck("pybullet", "nominal world", None, "no such mesh", 0.1).text() == (
        "not made in PyBullet (nominal world): no such mesh")


def test_a_top_grasp_is_lifted_in_the_other_engine():
    config = OptimizeConfig(object="lego", mode="free")
    with GraspProblem(config) as problem:
        pose = top_grasp_pose(problem.executor, gap=0.073, roll=1.5708)
        here = problem.executor.lift(pose)
    there = cross_check(config, pose)
    assert there.engine == "mujoco" and there.lifted is not None
    assert here.success  # the pose lifts where it was made; the other engine says its own
    assert there.seconds > 0.0


def test_a_world_the_other_engine_cannot_build_is_not_a_failed_grasp(tmp_path):
    config = OptimizeConfig(object="lego", mode="free", engine="mujoco")
    missing = OptimizeConfig(object=str(tmp_path / "gone.obj"), mode="free")
    with GraspProblem(config) as problem:
        pose = top_grasp_pose(problem.executor, gap=0.073)
    result = cross_check(missing, pose)
    assert result.lifted is None and result.reason


def test_a_mujoco_runs_check_lifts_in_pybullets_perturbed_world():
    config = OptimizeConfig(object="lego", mode="free", engine="mujoco", seed=4)
    with GraspProblem(config) as problem:
        spec = check_world(problem)
        assert spec is not None and spec.engine == "pybullet"
        assert spec.perturbation == PerturbationSpec() and spec.seed == 4
        world, words = perturbed_world(problem)
        assert isinstance(world, PerturbedExecutor) and words.endswith(", in PyBullet")
