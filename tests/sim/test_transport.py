"""The transport test: its motion against the minimum-jerk profile's closed form, and real
physics in both engines on a box (a centred grasp carried, a corner pinch under low friction
dropped) and on the arm (a path it cannot follow is a reason, not a drop); in PyBullet, a grasp
whose stated path the arm cannot follow is carried along the first candidate it can."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.outcome import GraspPose
from graspbo.sim.arm_mount import pose_frame
from graspbo.sim.executor import SimExecutor, top_grasp_pose
from graspbo.sim.mounts import ArmMount
from graspbo.sim.perturbed import PerturbedExecutor
from graspbo.sim.transport import (
    CARRY_HEADINGS,
    CARRY_SENSES,
    PATH_SEGMENTS,
    SLIP_LIMIT,
    TransportSettings,
    carry_candidates,
    carry_choice,
    carry_schedule,
    minimum_jerk,
    transport_path,
)
from graspbo.transforms import axis_angle, matrix_to_quaternion, rotation_angle
from graspbo.world.perturbation import PerturbationSpec

#: A 6 x 6 x 8 cm box of 200 g (a small grocery item), inertia of a uniform solid.
BOX_URDF = """<?xml version="1.0"?>
<robot name="box"><link name="box">
  <inertial><origin xyz="0 0 0"/><mass value="0.2"/>
    <inertia ixx="1.667e-4" iyy="1.667e-4" izz="1.2e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual><geometry><box size="0.06 0.06 0.08"/></geometry></visual>
  <collision><geometry><box size="0.06 0.06 0.08"/></geometry></collision>
</link></robot>
"""


@pytest.fixture(scope="module", params=["pybullet", "mujoco"])
def box(request: pytest.FixtureRequest,
        tmp_path_factory: pytest.TempPathFactory) -> SimExecutor | MujocoExecutor:
    """The free hand over the box, in each engine (one test body, two engines)."""
    path = Path(tmp_path_factory.mktemp("box")) / "box.urdf"
    path.write_text(BOX_URDF)
    build = SimExecutor.build if request.param == "pybullet" else MujocoExecutor.build
    with build(path) as executor:
        yield executor


@pytest.fixture(scope="module", params=["pybullet", "mujoco"])
def heavy_box(request: pytest.FixtureRequest,
              tmp_path_factory: pytest.TempPathFactory) -> SimExecutor | MujocoExecutor:
    """The free hand over the box at 500 g (a full carton), in each engine."""
    path = Path(tmp_path_factory.mktemp("heavy")) / "box.urdf"
    path.write_text(BOX_URDF.replace('mass value="0.2"', 'mass value="0.5"').replace(
        'ixx="1.667e-4" iyy="1.667e-4" izz="1.2e-4"',
        'ixx="4.1675e-4" iyy="4.1675e-4" izz="3.0e-4"'))
    build = SimExecutor.build if request.param == "pybullet" else MujocoExecutor.build
    with build(path) as executor:
        yield executor


def palm_position(executor: SimExecutor | MujocoExecutor) -> np.ndarray:
    """Where the palm frame is now, world frame, in either engine."""
    scene = executor.scene
    if isinstance(scene, MujocoScene):
        return scene.data.xpos[scene.palm_body].copy()
    return scene.hand.palm_pose()[0]


def test_the_move_peaks_at_the_stated_acceleration() -> None:
    settings = TransportSettings(move=(0.0, -0.25), peak_acceleration=5.0)
    dt = 1e-4
    # the move is the first half of the path's fraction: position = 2 * fraction * distance
    fractions = np.array(carry_schedule(settings, dt))
    moving = 2.0 * fractions[: math.ceil(settings.move_time / dt)] * 0.25
    acceleration = np.diff(moving, 2) / dt**2
    assert np.max(np.abs(acceleration)) == pytest.approx(5.0, rel=1e-3)
    assert settings.move_time == pytest.approx(math.sqrt(10 * 0.25 / (math.sqrt(3) * 5.0)))
    assert minimum_jerk(0.0) == 0.0 and minimum_jerk(1.0) == 1.0
    assert minimum_jerk(0.5) == pytest.approx(0.5)


def test_the_path_moves_then_turns_about_the_approach_axis() -> None:
    start = np.eye(4)
    start[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm down
    start[:3, 3] = [0.1, 0.2, 0.3]
    frames = transport_path(start, TransportSettings(move=(0.05, -0.25)))
    assert frames.shape == (2 * PATH_SEGMENTS + 1, 4, 4)
    np.testing.assert_allclose(frames[0], start)
    np.testing.assert_allclose(frames[-1][:3, 3], [0.15, -0.05, 0.3])
    np.testing.assert_allclose(frames[-1][:3, 2], start[:3, 2], atol=1e-12)  # same approach
    assert rotation_angle(start[:3, :3], frames[-1][:3, :3]) == pytest.approx(math.pi / 2)


def test_the_candidates_turn_the_move_then_the_wrist_the_other_way() -> None:
    start = np.eye(4)
    start[:3, :3] = np.diag([1.0, -1.0, -1.0])  # palm down
    start[:3, 3] = [0.1, 0.2, 0.3]
    settings = TransportSettings()
    frames = transport_path(start, settings)
    candidates = carry_candidates(frames)
    assert len(candidates) == len(CARRY_HEADINGS) * len(CARRY_SENSES)
    assert candidates[0] is frames  # the stated path first
    moved = PATH_SEGMENTS
    for index, path in enumerate(candidates):
        heading = CARRY_HEADINGS[index // len(CARRY_SENSES)]
        sense = CARRY_SENSES[index % len(CARRY_SENSES)]
        shift = axis_angle([0.0, 0.0, 1.0], [heading])[0] @ np.array([*settings.move, 0.0])
        np.testing.assert_allclose(path[moved, :3, 3], start[:3, 3] + shift, atol=1e-12)
        np.testing.assert_allclose(path[moved:, :3, 3], path[moved:moved + 1, :3, 3].repeat(
            PATH_SEGMENTS + 1, axis=0), atol=1e-12)  # the turn stays put
        for frame in path[: moved + 1]:
            np.testing.assert_allclose(frame[:3, :3], start[:3, :3], atol=1e-12)
        np.testing.assert_allclose(path[-1][:3, 2], start[:3, 2], atol=1e-12)  # same approach
        turned = axis_angle(start[:3, 2], [sense * settings.wrist_angle])[0] @ start[:3, :3]
        np.testing.assert_allclose(path[-1][:3, :3], turned, atol=1e-12)
        # what a result names for this candidate, read back from the path's geometry
        move = path[moved, :3, 3] - start[:3, 3]
        stated = np.array([*settings.move, 0.0])
        measured_heading = math.atan2(np.cross(stated, move)[2], float(stated @ move))
        wrist = path[-1][:3, :3] @ start[:3, :3].T  # the turn, about the approach axis
        sine_axis = 0.5 * np.array([wrist[2, 1] - wrist[1, 2], wrist[0, 2] - wrist[2, 0],
                                    wrist[1, 0] - wrist[0, 1]])
        measured_sense = math.copysign(1.0, float(sine_axis @ start[:3, 2]))
        chosen_heading, chosen_sense = carry_choice(index)
        assert math.cos(chosen_heading - measured_heading) == pytest.approx(1.0)
        assert chosen_sense == measured_sense


def test_a_centred_tight_grasp_carries_the_box(box: SimExecutor | MujocoExecutor) -> None:
    pose = top_grasp_pose(box, gap=0.01)
    outcome = box.execute(pose, transport=True)
    result = outcome.transport
    assert result is not None and result.success, result
    assert result.lift is not None and result.lift.success
    assert result.slip < 0.1 * SLIP_LIMIT and result.turn < math.radians(1.0)
    # the palm really went there: 25 cm toward the arm, 10 cm up
    np.testing.assert_allclose(palm_position(box), pose.position + np.array([0.0, -0.25, 0.10]),
                               atol=0.005)
    assert box.transport(pose) == result  # the same pose, the same carry
    assert (result.heading, result.wrist_sense) == (0.0, 1.0)  # a free hand: the stated path


def test_a_corner_pinch_under_low_friction_lifts_but_is_not_carried(
        heavy_box: SimExecutor | MujocoExecutor) -> None:
    # The fingers across a top corner of the 500 g box at a friction coefficient of 0.15
    # (wet plastic): the still lift holds, the accelerations and the turn of the carry do
    # not. The grasp centred on the same box, at the same friction, is carried.
    pinch = top_grasp_pose(heavy_box, gap=0.01, offset=(0.022, 0.022), roll=math.pi / 4)
    heavy_box.scene.set_friction(0.15)
    try:
        result = heavy_box.transport(pinch)
        centred = heavy_box.transport(top_grasp_pose(heavy_box, gap=0.01))
    finally:
        heavy_box.scene.set_friction(heavy_box.scene.nominal_friction)
    assert result.lift is not None and result.lift.success, result
    assert not result.success and result.reason == "dropped", result
    assert centred.success, centred


def test_in_pybullet_the_light_box_pinched_at_its_corner_is_not_carried(tmp_path) -> None:
    # The 200 g box pinched right at its corner (2.5 cm off centre, friction 0.1): PyBullet's
    # fingers reach it and the lift holds, the carry does not. In MuJoCo the same pose ends
    # "not_grasped" at any friction (measured from 0.1 to 0.4): the engines part at the corner.
    path = tmp_path / "box.urdf"
    path.write_text(BOX_URDF)
    with SimExecutor.build(path) as box:
        pose = top_grasp_pose(box, gap=0.01, offset=(0.025, 0.025), roll=math.pi / 4)
        box.scene.set_friction(0.1)
        result = box.transport(pose)
    assert result.lift is not None and result.lift.success, result
    assert not result.success and result.reason == "dropped", result


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_on_the_arm_a_path_it_cannot_follow_is_a_reason_not_a_drop(engine: str) -> None:
    build = SimExecutor.build if engine == "pybullet" else MujocoExecutor.build
    with build("chips_can", mount="arm") as arm:
        pose = top_grasp_pose(arm, gap=0.01)
        toward = arm.transport(pose)
        assert toward.success, toward
        arm.transport_settings = TransportSettings(move=(0.0, 1.0))  # a metre away from it
        away = arm.transport(pose)
    assert away.lift is not None and away.lift.success
    assert not away.success and away.reason == "transport_unreachable"


def side_pose(executor: SimExecutor, azimuth: float, elevation: float = 0.5,
              height: float = 0.07, distance: float = 0.10) -> GraspPose:
    """The palm ``distance`` from a point at ``height`` on the object's vertical centre line,
    approaching it from the world ``azimuth`` tilted down by ``elevation`` (radians), the
    fingers' closing axis horizontal."""
    lower, upper = executor.object_bounds
    target = np.array([(lower[0] + upper[0]) / 2.0, (lower[1] + upper[1]) / 2.0, height])
    approach = np.array([math.cos(azimuth) * math.cos(elevation),
                         math.sin(azimuth) * math.cos(elevation), -math.sin(elevation)])
    x = np.cross([0.0, 0.0, 1.0], approach)
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(approach, x), approach])
    return GraspPose(position=target - distance * approach,
                     orientation=matrix_to_quaternion(rotation))


@pytest.mark.slow
def test_on_the_arm_a_grasp_off_the_stated_path_is_carried_the_first_way_it_can() -> None:
    # The mug grasped from the side, from the +y side of the table (away from the arm's base):
    # the arm cannot follow the stated carry from there, but can another one of the list.
    with SimExecutor.build("ycb_mug", mount="arm") as arm:
        pose = side_pose(arm, math.pi / 2)
        mount = arm.mount
        assert isinstance(mount, ArmMount)
        placement = mount.place(arm.scene, pose, arm.closing.penetration_tolerance)
        lift = mount._lift_motion(pose, placement, arm.lift_settings.height)
        assert not isinstance(lift, str)
        lifted = lift(1.0)
        mount.arm.set_joints(lifted)  # where the lift's IK path ends
        start = pose_frame(pose)
        start[2, 3] += arm.lift_settings.height
        frames = transport_path(start, arm.transport_settings)
        plan = mount.carry_plan(frames)
        assert plan is not None and plan[0] > 0
        np.testing.assert_array_equal(mount.arm.joint_angles(), lifted)  # planning only
        for candidate in carry_candidates(frames)[: plan[0]]:
            assert mount._plan(lifted, candidate[1:]) is None
        assert mount.carry_plan(frames) is not None
        assert mount.carry_plan(frames)[0] == plan[0]  # deterministic
        result = arm.transport(pose)
        assert result == arm.transport(pose)
    assert (result.heading, result.wrist_sense) == carry_choice(plan[0]) != (0.0, 1.0)
    assert result.lift is not None and result.lift.success, result
    assert result.reason != "transport_unreachable"
    assert result.success, result


def test_the_perturbed_world_carries_with_the_draws_of_its_lift(
        box: SimExecutor | MujocoExecutor) -> None:
    world = PerturbedExecutor(box, PerturbationSpec(), seed=3)
    pose = top_grasp_pose(box, gap=0.01)
    for attempt in (0, 1):
        carried = world.transport(pose, attempt=attempt)
        assert carried.lift == world.lift(pose, attempt=attempt)  # the same placement
        assert carried == world.transport(pose, attempt=attempt)
    assert box.scene.friction == box.scene.nominal_friction
