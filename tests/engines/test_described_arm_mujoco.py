"""The Panda gripper on the Panda arm in MuJoCo, against PyBullet: the same arm part of the
description's URDF, the same capability map and IK, each engine's own collision verdicts and
physics."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.executor import Executor
from graspbo.outcome import GraspPose
from graspbo.robots import describe_robot
from graspbo.robots.hand import DescribedHand
from graspbo.sim.executor import SimExecutor
from graspbo.sim.robot_parts import robot_hand
from graspbo.transforms import matrix_to_quaternion, rpy_matrix
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

# The arm's capability map is built once (or read from the cache) and every test drives it.
pytestmark = pytest.mark.slow

DESCRIPTION = describe_robot("panda")
HAND = robot_hand(DESCRIPTION)
#: The Panda's flat pads run from 35 to 54 mm beyond the palm frame.
PAD_START = 0.035
FINGER_FORCE = 70.0


@pytest.fixture(scope="module")
def worlds() -> Iterator[dict[str, Executor]]:
    """The Panda on its arm beside the Lego brick, in both engines, from the one factory."""
    assert isinstance(HAND, DescribedHand)
    specs = {engine: WorldSpec(ObjectSpec("lego"), RobotSpec(name="panda", mount="arm"),
                               engine=engine) for engine in ("mujoco", "pybullet")}
    mujoco, bullet = build_world(specs["mujoco"]), build_world(specs["pybullet"])
    assert isinstance(mujoco, MujocoExecutor) and isinstance(bullet, SimExecutor)
    yield {"pybullet": bullet, "mujoco": mujoco}
    mujoco.close()
    bullet.close()


def _top(world: Executor, yaw: float) -> GraspPose:
    lower, upper = world.object_bounds
    centre = (lower + upper) / 2.0
    down = rpy_matrix(0.0, 0.0, yaw) @ rpy_matrix(np.pi, 0.0, 0.0)
    return GraspPose(position=np.array([centre[0], centre[1], upper[2] + PAD_START]),
                     orientation=matrix_to_quaternion(down))


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2])
def test_a_top_pinch_of_the_lego_lifts_on_the_arm_in_both_engines(
        worlds: dict[str, Executor], yaw: float) -> None:
    angles = {}
    for engine, world in worlds.items():
        outcome = world.execute(_top(world, yaw), lift=True)
        assert outcome.feasible and outcome.failure is None, (engine, outcome.failure)
        forces: dict[int, float] = {}
        for contact in outcome.true_contacts:
            assert contact.finger is not None
            forces[contact.finger] = forces.get(contact.finger, 0.0) + contact.force
        assert sorted(forces) == [0, 1], engine
        for force in forces.values():
            assert force == pytest.approx(FINGER_FORCE, rel=0.25), engine
        assert outcome.lift is not None and outcome.lift.success, (engine, outcome.lift)
        assert outcome.lift.rise == pytest.approx(0.10, abs=0.01)
        angles[engine] = outcome.joint_angles
    np.testing.assert_allclose(angles["mujoco"], angles["pybullet"], atol=2e-3)


def test_the_engines_give_the_same_feasibility_verdicts(worlds: dict[str, Executor]) -> None:
    """150 random palm poses around the brick: the gate's and the mount's reasons agree pose
    for pose (measured: 150 of 150, of five kinds)."""
    rng = np.random.default_rng(0)
    lower, upper = worlds["pybullet"].object_bounds
    centre = (lower + upper) / 2.0
    poses = []
    for _ in range(150):
        quaternion = rng.normal(size=4)
        poses.append(GraspPose(position=centre + rng.uniform([-0.15, -0.15, 0.0],
                                                             [0.15, 0.15, 0.3]),
                               orientation=quaternion / np.linalg.norm(quaternion)))
    bullet = worlds["pybullet"].check_many(poses)
    mujoco = worlds["mujoco"].check_many(poses)
    assert len(set(bullet)) >= 4
    agree = sum(a == b for a, b in zip(bullet, mujoco, strict=True))
    assert agree >= 0.95 * len(poses), list(zip(bullet, mujoco, strict=True))


def test_without_its_arm_spec_a_described_hand_is_refused_on_the_arm() -> None:
    with pytest.raises(ValueError, match="on its arm in MuJoCo: not yet; use --engine pybullet"):
        MujocoExecutor.build("lego", "arm", hand=HAND)
