"""An object started from a rest pose lies in it, in both engines: the other engine's world of a
run grasps the object where the run's came to rest."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from graspbo.executor import object_rest
from graspbo.sim.world import TableSpec
from graspbo.transforms import axis_angle_quaternion, quaternion_multiply, quaternion_to_matrix
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

ENGINES = ("pybullet", "mujoco")
#: How far a rest may move when an engine settles the object it starts in (metres, degrees):
#: each engine's resting contact sinks a body by its own fraction of a millimetre (PyBullet's
#: collision margin leaves its objects about 1 mm higher than MuJoCo's).
REST_SHIFT, REST_TURN = 0.003, 3.0
#: How much wider than the object an engine's settled bounds may be, metres: PyBullet's are
#: found by rays shot at the box Bullet gives the compound (14 cm tall for this 4 cm of box)
#: and keep one ray step (1/47 of it, 3 mm) on each side; MuJoCo's are the parts' own.
RAY_SLACK = {"pybullet": 0.006, "mujoco": REST_SHIFT}

#: A 100 x 40 x 30 mm box 30 mm off its link's origin, its inertial frame (centre of mass at
#: 10, 5, 0 mm) turned 0.6 rad about z against the link.
TURNED_BOX_URDF = (
    '<?xml version="1.0"?><robot name="rest_box"><link name="base_link">'
    '<inertial><origin xyz="0.01 0.005 0" rpy="0 0 0.6"/><mass value="0.1"/>'
    '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
    '<collision><origin xyz="0.03 0 0"/><geometry><box size="0.1 0.04 0.03"/></geometry>'
    '</collision></link></robot>')
BOX_CENTER, BOX_SIZE = np.array([0.03, 0.0, 0.0]), np.array([0.1, 0.04, 0.03])
COM, INERTIAL_YAW = np.array([0.01, 0.005, 0.0]), 0.6


def _turn_degrees(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    cosine = abs(float(np.dot(a[3:], b[3:])))
    return float(np.degrees(2.0 * np.arccos(min(cosine, 1.0))))


def _rest_of(spec: WorldSpec) -> tuple[tuple[float, ...], tuple[np.ndarray, np.ndarray]]:
    world = build_world(spec)
    try:
        rest = object_rest(world)
        assert rest is not None
        return rest, world.object_bounds
    finally:
        world.close()


@pytest.mark.parametrize("engine", ENGINES)
def test_a_box_started_on_its_side_lies_there_with_its_centre_of_mass_over_the_rest(
        engine: str, tmp_path: Path) -> None:
    """The box's link turned a quarter turn about its long (x) axis and 1.1 rad about the
    vertical: it lies on its 100 x 30 mm side. The rest gives the base frame, the URDF's
    inertial frame (turned 0.6 rad against the link). The box's corners turned by the link's
    rotation give where it must lie: the centre of mass over the rest's (x, y), the lowest
    corner on the table, the bounds those of the turned box."""
    path = tmp_path / "rest_box.urdf"
    path.write_text(TURNED_BOX_URDF)
    link_quaternion = quaternion_multiply(axis_angle_quaternion([0.0, 0.0, 1.0], 1.1),
                                          axis_angle_quaternion([1.0, 0.0, 0.0], np.pi / 2))
    quaternion = quaternion_multiply(link_quaternion,
                                     axis_angle_quaternion([0.0, 0.0, 1.0], INERTIAL_YAW))
    rest = (0.02, -0.01, 0.5, *(float(q) for q in quaternion))
    spec = WorldSpec(ObjectSpec(str(path), rest=rest), engine=engine)  # type: ignore[arg-type]
    settled, (lower, upper) = _rest_of(spec)

    link = quaternion_to_matrix(link_quaternion)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    corners = (BOX_CENTER + corners * BOX_SIZE / 2.0 - COM) @ link.T  # about the centre of mass
    com_height = TableSpec().top_height - corners[:, 2].min()
    expected = np.array([0.02, -0.01, com_height])
    np.testing.assert_allclose(settled[:3], expected, atol=REST_SHIFT)
    assert _turn_degrees(settled, rest) < REST_TURN
    extent = upper - lower
    assert np.all(extent >= np.ptp(corners, axis=0) - REST_SHIFT), extent
    assert np.all(extent <= np.ptp(corners, axis=0) + RAY_SLACK[engine]), extent


@pytest.mark.parametrize("engine", ENGINES)
def test_the_rest_an_executor_reports_is_its_settled_centre_of_mass(
        engine: str, objects: dict[str, Path]) -> None:
    world = build_world(WorldSpec(ObjectSpec(str(objects["box"])), engine=engine))  # type: ignore[arg-type]
    try:
        rest = object_rest(world)
        assert rest is not None
        np.testing.assert_allclose(rest[:3], world.object_center, atol=1e-9)
        assert np.isclose(np.linalg.norm(rest[3:]), 1.0)
    finally:
        world.close()


def test_the_duck_started_where_the_other_engine_rested_it_stays_there() -> None:
    """pybullet_data's duck, placed by the rule of either engine, topples onto its base in
    PyBullet and stays on its side in MuJoCo; started from the other engine's rest, each
    engine keeps it there."""
    duck = str(Path(pybullet_data.getDataPath()) / "duck_vhacd.urdf")
    placed = WorldSpec(ObjectSpec(duck), robot=RobotSpec(mount="free"))
    rests = {engine: _rest_of(replace(placed, engine=engine))[0] for engine in ENGINES}
    for engine, other in zip(ENGINES, reversed(ENGINES), strict=True):
        started = replace(placed, engine=engine, object=replace(placed.object,
                                                                 rest=rests[other]))
        settled, _ = _rest_of(started)
        shift = np.linalg.norm(np.subtract(settled[:3], rests[other][:3]))
        assert shift < REST_SHIFT, (engine, shift)
        assert _turn_degrees(settled, rests[other]) < REST_TURN, engine
