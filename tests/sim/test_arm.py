"""The arm beside the workbench: kinematics against PyBullet, IK verified by FK, the gate."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMap, CapabilitySpec
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilitySettings
from graspbo.sim.arm.kinematics import SerialChain
from graspbo.sim.arm.robot import Arm, ArmError, ArmSpec, pose_error
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.world import TableSpec, create_table
from graspbo.transforms import matrix_to_quaternion, quaternion_to_matrix, rpy_matrix, transform

TABLE = TableSpec()
PALM = HandSpec().palm_size[2]
DOWN = rpy_matrix(math.pi, 0.0, 0.0)  # palm +z (approach) along world -z


@pytest.fixture(scope="module")
def coarse_map() -> CapabilityMap:
    return capability_map_for(ArmSpec(), TABLE, PALM, CapabilitySpec.coarse())


@pytest.fixture(scope="module")
def world(coarse_map: CapabilityMap) -> Iterator[tuple[Arm, FeasibilityGate, int]]:
    client = p.connect(p.DIRECT)
    try:
        table = create_table(client, TABLE)
        arm = Arm(client, ArmSpec(), TABLE, PALM)
        yield arm, FeasibilityGate(arm, coarse_map, [table]), table
    finally:
        p.disconnect(client)


@pytest.mark.slow
def test_numpy_forward_kinematics_matches_pybullet(world: tuple[Arm, FeasibilityGate, int]
                                                   ) -> None:
    arm, _, _ = world
    rng = np.random.default_rng(1)
    q = rng.uniform(arm.lower, arm.upper, (20, arm.chain.dof))
    frames = arm.palm_frames(q)
    for qi, frame in zip(q, frames, strict=True):
        arm.set_joints(qi)
        position_error, angle_error = pose_error(arm.palm_frame(), frame)
        assert position_error < 1e-6 and angle_error < 1e-6


def test_quaternion_conversions_agree_with_pybullet() -> None:
    rng = np.random.default_rng(2)
    quaternions = rng.normal(size=(50, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    matrices = quaternion_to_matrix(quaternions)
    for quaternion, matrix in zip(quaternions, matrices, strict=True):
        expected = np.array(p.getMatrixFromQuaternion(quaternion.tolist())).reshape(3, 3)
        np.testing.assert_allclose(matrix, expected, atol=1e-12)
    back = matrix_to_quaternion(matrices)
    # q and -q are the same rotation
    np.testing.assert_allclose(np.abs(np.sum(back * quaternions, axis=1)), 1.0, atol=1e-12)


@pytest.mark.slow
def test_ik_recovers_poses_of_random_configurations(world: tuple[Arm, FeasibilityGate, int]
                                                    ) -> None:
    arm, _, _ = world
    rng = np.random.default_rng(3)
    q = rng.uniform(arm.lower, arm.upper, (40, arm.chain.dof))
    solved = 0
    for target in arm.palm_frames(q):
        solution = arm.solve_ik(target)
        if solution is None:
            continue
        solved += 1
        # Verified independently by the NumPy chain, not by the PyBullet FK IK used.
        reached = arm.palm_frames(solution.q[None])[0]
        position_error, angle_error = pose_error(reached, target)
        assert position_error < 0.005 and angle_error < math.radians(3.0)
        assert np.all(solution.q >= arm.lower) and np.all(solution.q <= arm.upper)
    assert solved >= 38


def test_tracking_steps_from_the_previous_configuration_only(
        world: tuple[Arm, FeasibilityGate, int], monkeypatch: pytest.MonkeyPatch) -> None:
    arm, _, _ = world
    rng = np.random.default_rng(4)
    start = rng.uniform(0.5 * arm.lower, 0.5 * arm.upper)
    step = start + rng.uniform(-0.02, 0.02, start.size)  # the next configuration of a path
    target = arm.palm_frames(step[None])[0]
    solution = arm.track(target, start)
    assert solution is not None
    # verified by the NumPy chain, and on the path: near where it started
    position_error, angle_error = pose_error(arm.palm_frames(solution.q[None])[0], target)
    assert position_error < 0.005 and angle_error < math.radians(3.0)
    assert np.max(np.abs(solution.q - start)) < 0.2
    calls = []
    solve = p.calculateInverseKinematics

    def counted(*args, **kwargs):
        calls.append(1)
        return solve(*args, **kwargs)

    monkeypatch.setattr(p, "calculateInverseKinematics", counted)
    far = target.copy()
    far[:3, 3] += [5.0, 0.0, 0.0]  # out of reach: every attempt fails
    assert arm.track(far, start) is None
    assert len(calls) == arm.spec.ik_rounds  # one seed's rounds
    calls.clear()
    assert arm.solve_ik(far, first_seeds=start) is None
    assert len(calls) == (arm.spec.ik_restarts + 1) * arm.spec.ik_rounds


@pytest.mark.slow
def test_pose_in_front_at_table_height_is_feasible(world: tuple[Arm, FeasibilityGate, int]
                                                   ) -> None:
    arm, gate, _ = world
    target = transform(DOWN, [0.0, -0.15, 0.10])
    result = gate.check(target)
    assert result.feasible and result.reason is None
    reached = arm.palm_frames(result.solution.q[None])[0]
    position_error, angle_error = pose_error(reached, target)
    assert position_error < 0.005 and angle_error < math.radians(3.0)
    # the approach starts 8 cm behind the pose along its axis and ends at the grasp config
    start = arm.palm_frames(result.path[0][None])[0]
    np.testing.assert_allclose(start[:3, 3], [0.0, -0.15, 0.18], atol=0.005)
    np.testing.assert_allclose(result.path[-1], result.solution.q)


@pytest.mark.slow
def test_pose_behind_the_base_is_outside_the_map(world: tuple[Arm, FeasibilityGate, int]
                                                 ) -> None:
    _, gate, _ = world
    result = gate.check(transform(DOWN, [0.0, -1.05, 0.3]))
    assert not result.feasible and result.reason == "outside_capability_map"


@pytest.mark.slow
def test_pose_under_the_table_top_collides_with_the_workbench(
        world: tuple[Arm, FeasibilityGate, int]) -> None:
    arm, gate, table = world
    result = gate.check(transform(DOWN, [0.0, -0.15, -0.03]))
    assert not result.feasible and result.reason == "workbench_collision"
    assert result.solution is not None  # reachable, but the arm is in the table
    arm.set_joints(result.solution.q)
    assert arm.links_touching(table)


@pytest.mark.slow
def test_self_collision_is_reported(world: tuple[Arm, FeasibilityGate, int]) -> None:
    arm, gate, _ = world
    rng = np.random.default_rng(4)
    for q in rng.uniform(arm.lower, arm.upper, (500, arm.chain.dof)):
        arm.set_joints(q)
        if arm.in_self_collision() and not gate.touches_workbench():
            assert gate.collision_reason() == "self_collision"
            break
    else:
        pytest.fail("no self-colliding configuration among 500 random ones")
    arm.set_joints(np.array([0.0, 0.6, 0.0, -1.4, 0.0, 1.0, 0.0]))
    assert gate.collision_reason() is None


@pytest.mark.slow
def test_approach_from_a_longer_standoff_collides(world: tuple[Arm, FeasibilityGate, int],
                                                  coarse_map: CapabilityMap) -> None:
    arm, gate, table = world
    # A side approach tilted 20 degrees upward, 16 cm over the table: backing off along the
    # approach axis brings the arm down toward the table top.
    target = transform(rpy_matrix(0.0, -(math.pi / 2 - math.radians(20)), 0.0), [0, -0.1, 0.16])
    assert gate.check(target).feasible
    far = FeasibilityGate(arm, coarse_map, [table], FeasibilitySettings(standoff=0.15))
    assert far.check(target).reason == "approach_collision"


@pytest.mark.slow
def test_gate_is_deterministic(world: tuple[Arm, FeasibilityGate, int]) -> None:
    _, gate, _ = world
    rng = np.random.default_rng(5)
    frames = []
    for _ in range(12):
        rotation = quaternion_to_matrix(rng.normal(size=4))
        frames.append(transform(rotation, rng.uniform([-0.4, -0.45, 0.0], [0.4, 0.3, 0.4])))
    first = [gate.check(frame) for frame in frames]
    second = [gate.check(frame) for frame in reversed(frames)][::-1]
    for a, b in zip(first, second, strict=True):
        assert a.reason == b.reason
        if a.solution is not None:
            np.testing.assert_array_equal(a.solution.q, b.solution.q)
    assert len({r.reason for r in first}) >= 2  # the sample exercises more than one outcome


def test_spec_validation_names_the_problem() -> None:
    with pytest.raises(ArmError, match="ik_restarts"):
        ArmSpec(ik_restarts=0)
    with pytest.raises(ArmError, match="not found"):
        ArmSpec(urdf="no/such/arm.urdf").urdf_path  # noqa: B018


def test_chain_reads_the_iiwa_limits() -> None:
    chain = SerialChain.from_urdf(ArmSpec().urdf_path)
    degrees = np.degrees(chain.upper)
    np.testing.assert_allclose(degrees, [170, 120, 170, 120, 170, 120, 175], atol=1e-6)
    np.testing.assert_allclose(chain.lower, -chain.upper)
