"""The executor contract of the free hand, one test body run in both engines."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from graspbo.executor import Executor, Renders, SurfaceQueries
from graspbo.grasp.metrics import force_closure
from graspbo.outcome import GraspPose
from graspbo.sim.executor import top_grasp_pose
from graspbo.sim.scene import BOUNDS_RAYS
from graspbo.world import ObjectSpec, WorldSpec, build_world

ENGINES = ("pybullet", "mujoco")
#: How far the two engines' bounds and centres of the same settled box may differ, metres: the
#: PyBullet box is found by a grid of rays and keeps one grid step of slack (1/47 of the span,
#: 1.7 mm on 80 mm), and each engine's resting contact sinks the box by a fraction of a mm.
AGREEMENT = 0.002


@pytest.fixture(scope="module", params=ENGINES)
def box_world(request: pytest.FixtureRequest, objects: dict[str, Path]) -> Iterator[Executor]:
    """The free hand and the box, in one engine."""
    world = build_world(WorldSpec(ObjectSpec(str(objects["box"])), engine=request.param,
                                  sensing="tactile"))
    yield world
    world.close()


@pytest.fixture(scope="module")
def reference_bounds(objects: dict[str, Path]) -> dict[str, tuple[np.ndarray, ...]]:
    """Bounds and centre of the box in each engine."""
    found = {}
    for engine in ENGINES:
        world = build_world(WorldSpec(ObjectSpec(str(objects["box"])), engine=engine))
        found[engine] = (*world.object_bounds, world.object_center)
        world.close()
    return found


def _top(world: Executor, **kwargs: float) -> GraspPose:
    return top_grasp_pose(world, **kwargs)  # type: ignore[arg-type]


def test_bounds_and_centre_agree_between_engines(
        reference_bounds: dict[str, tuple[np.ndarray, ...]]) -> None:
    bullet, mujoco = reference_bounds["pybullet"], reference_bounds["mujoco"]
    for a, b in zip(bullet, mujoco, strict=True):
        np.testing.assert_allclose(a, b, atol=AGREEMENT)
    np.testing.assert_allclose(mujoco[1] - mujoco[0], [0.05, 0.05, 0.08], atol=AGREEMENT)


#: A 100 x 40 x 30 mm box 30 mm off its link's origin, whose URDF turns its inertial frame
#: (centre of mass at 10, 5, 0 mm) 0.6 rad about z against the link.
TURNED_BOX_URDF = (
    '<?xml version="1.0"?><robot name="turned_box"><link name="base_link">'
    '<inertial><origin xyz="0.01 0.005 0" rpy="0 0 0.6"/><mass value="0.1"/>'
    '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
    '<collision><origin xyz="0.03 0 0"/><geometry><box size="0.1 0.04 0.03"/></geometry>'
    '</collision></link></robot>')


def test_both_engines_place_an_object_whose_urdf_turns_its_inertial_frame_alike(
        tmp_path: Path) -> None:
    """PyBullet places a body by its base frame, the URDF's inertial frame: turned 0.6 rad
    against the link, the box lies turned -0.6 rad in the world, its bounds those of a 100 x
    40 mm rectangle turned by 0.6 rad, and the turn about the centre of mass after the box was
    centred leaves it 12 mm off centre. MuJoCo places it the same way (it once put the link at
    the yaw, the object turned 0.6 rad against PyBullet's, and centred its box)."""
    path = tmp_path / "turned_box.urdf"
    path.write_text(TURNED_BOX_URDF)
    c, s = np.cos(0.6), np.sin(0.6)
    turned = [0.1 * c + 0.04 * s, 0.1 * s + 0.04 * c, 0.03]
    found = {}
    for engine in ENGINES:
        world = build_world(WorldSpec(ObjectSpec(str(path)), engine=engine))
        found[engine] = world.object_bounds
        world.close()
        lower, upper = found[engine]
        np.testing.assert_allclose(upper - lower, turned, atol=AGREEMENT)
    for a, b in zip(found["pybullet"], found["mujoco"], strict=True):
        np.testing.assert_allclose(a, b, atol=AGREEMENT)


#: An L of two boxes: a 100 x 20 mm bar and a 20 x 60 mm bar on its end, 30 mm tall.
L_URDF = (
    '<?xml version="1.0"?><robot name="l_shape"><link name="base_link">'
    '<inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
    '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
    '<collision><geometry><box size="0.1 0.02 0.03"/></geometry></collision>'
    '<collision><origin xyz="0.04 0.04 0"/><geometry><box size="0.02 0.06 0.03"/></geometry>'
    '</collision></link></robot>')


def test_both_engines_place_a_turned_object_alike(tmp_path: Path) -> None:
    """Placed turned by 0.5 rad, PyBullet centres the turned box of the link-frame box, not
    the turned object's own box, which an L does not share: its link-frame box (x -50..50,
    y -10..70 mm) has its centre turned onto the origin. Both engines' bounds are that L's
    (MuJoCo's exact; PyBullet's ray box may keep one ray step more on a side). MuJoCo once
    centred the L's own box."""
    path = tmp_path / "l_shape.urdf"
    path.write_text(L_URDF)
    yaw = 0.5
    corners = np.array([[x, y] for x in (-0.05, 0.05) for y in (-0.01, 0.01)]
                       + [[x, y] for x in (0.03, 0.05) for y in (0.01, 0.07)])
    turn = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    placed = (corners - [0.0, 0.03]) @ turn.T
    expected_lower, expected_upper = placed.min(axis=0), placed.max(axis=0)
    for engine in ENGINES:
        world = build_world(WorldSpec(ObjectSpec(str(path), placement=(0.0, 0.0, yaw)),
                                      engine=engine))
        lower, upper = (bound[:2] for bound in world.object_bounds)
        world.close()
        ray_step = np.ptp(placed, axis=0) / (BOUNDS_RAYS - 1)
        slack = AGREEMENT + (ray_step if engine == "pybullet" else 0.0)
        assert np.all(lower <= expected_lower + AGREEMENT), (engine, lower)
        assert np.all(upper >= expected_upper - AGREEMENT), (engine, upper)
        assert np.all(lower >= expected_lower - slack), (engine, lower)
        assert np.all(upper <= expected_upper + slack), (engine, upper)


def test_world_is_an_executor(box_world: Executor) -> None:
    assert isinstance(box_world, Executor)
    assert isinstance(box_world, SurfaceQueries) and isinstance(box_world, Renders)
    assert box_world.finger_length == pytest.approx(0.095)


def test_check_refuses_a_palm_inside_the_table(box_world: Executor) -> None:
    lower, upper = box_world.object_bounds
    inside = GraspPose(position=[upper[0] + 0.15, 0.0, lower[2] - 0.005],
                       orientation=[0.0, 0.0, 0.0, 1.0])
    above = GraspPose(position=[upper[0] + 0.15, 0.0, lower[2] + 0.3],
                      orientation=[0.0, 0.0, 0.0, 1.0])
    assert box_world.check_many([inside, above]) == ["workbench_collision", None]
    outcome = box_world.execute(inside)
    assert not outcome.feasible and outcome.infeasible_reason == "workbench_collision"


def test_surface_distance_of_a_top_pose_is_its_gap(box_world: Executor) -> None:
    pose = _top(box_world, gap=0.01)
    miss = GraspPose(position=pose.position + np.array([0.3, 0.0, 0.0]),
                     orientation=pose.orientation)
    distances = box_world.surface_distances([pose, miss])
    assert distances[0] == pytest.approx(0.01, abs=0.002)
    assert distances[1] == np.inf


def test_top_grasp_of_the_box_touches_with_three_fingers_in_force_closure(
        box_world: Executor) -> None:
    outcome = box_world.execute(_top(box_world))
    assert outcome.feasible and outcome.failure is None
    assert sorted(c.finger for c in outcome.true_contacts) == [0, 1, 2]
    assert all(c.force > 1.0 for c in outcome.true_contacts)
    assert force_closure(outcome.true_contacts, mu=0.5, center=box_world.object_center,
                         torque_scale=outcome.torque_scale)
    assert len(outcome.tactile_contacts) == 3 and outcome.n_fingertip_contacts >= 10
    assert outcome.true_jacobian is not None and outcome.true_jacobian.shape == (9, 6)
    assert outcome.joint_angles.shape == (6,)
    assert outcome.object_displacement < 0.03


def test_same_pose_twice_gives_the_same_outcome(box_world: Executor) -> None:
    pose = _top(box_world, roll=0.3)
    first, second = box_world.execute(pose), box_world.execute(pose)
    np.testing.assert_array_equal(first.joint_angles, second.joint_angles)
    assert first.taxels is not None and second.taxels is not None
    np.testing.assert_array_equal(first.taxels, second.taxels)


def test_lift_of_a_centred_grasp_holds(box_world: Executor) -> None:
    result = box_world.lift(_top(box_world))
    assert result.success, result
    assert result.rise == pytest.approx(0.10, abs=0.01) and result.slip < 0.005


def test_the_transport_of_a_centred_grasp_carries_after_the_lift_test(
        box_world: Executor) -> None:
    from graspbo.sim.perturbed import CarryingExecutor

    assert isinstance(box_world, CarryingExecutor)  # both engines make the transport test
    pose = _top(box_world)
    carried = box_world.transport(pose)
    assert carried.success, carried
    assert carried.lift == box_world.lift(pose)  # its lift is the lift test's, step for step


def test_metric_references_are_positive(box_world: Executor) -> None:
    references = box_world.metric_references(0.5, 8)
    assert references.eps > 0.0 and references.iso > 0.0 and 0.0 < references.uni <= 1.0
