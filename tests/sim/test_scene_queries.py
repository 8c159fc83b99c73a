"""The PyBullet scene's queries of its bodies, each against a fact set up independently of it:
a velocity given to the object, a body placed into the object or apart from it, contacts
PyBullet reports."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.objects.catalogue import ObjectModel
from graspbo.sim.scene import Scene
from graspbo.sim.world import PhysicsSettings, TableSpec

#: Half extents of the object, a 50 x 50 x 80 mm box, metres.
BOX_HALF = np.array([0.025, 0.025, 0.04])
#: Half extent of the probe body's cubes, metres.
PROBE_HALF = 0.01
IDENTITY = [0.0, 0.0, 0.0, 1.0]


@pytest.fixture(scope="module")
def scene(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Scene]:
    """The box settled on the table, the hand parked above it."""
    size = " ".join(str(2 * h) for h in BOX_HALF)
    urdf = tmp_path_factory.mktemp("scene_queries") / "box.urdf"
    urdf.write_text(
        '<?xml version="1.0"?><robot name="box"><link name="base_link">'
        '<inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
        f'<collision><geometry><box size="{size}"/></geometry></collision></link></robot>')
    built = Scene(ObjectModel("box", Path(urdf), str(urdf)), HandSpec(), PhysicsSettings(),
                  TableSpec())
    built.save()
    yield built
    built.close()


def _probe(scene: Scene, base: np.ndarray, links: list[np.ndarray]) -> int:
    """A static body of small cubes: its base at ``base``, a link at each world point of
    ``links`` (fixed joints)."""
    client = scene.client
    cube = p.createCollisionShape(p.GEOM_BOX, halfExtents=[PROBE_HALF] * 3,
                                  physicsClientId=client)
    count = len(links)
    return p.createMultiBody(
        0.0, cube, -1, base.tolist(), IDENTITY,
        linkMasses=[0.0] * count, linkCollisionShapeIndices=[cube] * count,
        linkVisualShapeIndices=[-1] * count,
        linkPositions=[(point - base).tolist() for point in links],
        linkOrientations=[IDENTITY] * count,
        linkInertialFramePositions=[[0.0, 0.0, 0.0]] * count,
        linkInertialFrameOrientations=[IDENTITY] * count,
        linkParentIndices=[0] * count, linkJointTypes=[p.JOINT_FIXED] * count,
        linkJointAxis=[[0.0, 0.0, 1.0]] * count, physicsClientId=client)


def test_the_object_speed_is_the_velocity_it_was_given(scene: Scene) -> None:
    scene.restore()
    assert scene.object_speed() == pytest.approx(0.0, abs=1e-3)  # settled
    p.resetBaseVelocity(scene.object, [0.3, -0.4, 1.2], [2.0, 0.0, 0.0],
                        physicsClientId=scene.client)
    assert scene.object_speed() == pytest.approx(1.3)  # |(0.3, -0.4, 1.2)|, spin left out


def test_a_link_inside_the_object_is_listed_and_one_apart_is_not(scene: Scene) -> None:
    scene.restore()
    centre = scene.object_position()
    apart = centre + np.array([0.0, 0.3, 0.0])
    probe = _probe(scene, centre + np.array([0.3, 0.0, 0.0]), [apart, centre])
    try:
        scene.detect_collisions()
        # The cube at the centre reaches PROBE_HALF + BOX_HALF[0] (35 mm) past the nearest face.
        assert scene.links_penetrating_object(probe, 0.0) == [1]
        assert scene.links_penetrating_object(probe, 0.03) == [1]
        assert scene.links_penetrating_object(probe, 0.04) == []
        p.resetBasePositionAndOrientation(probe, centre.tolist(), IDENTITY,
                                          physicsClientId=scene.client)
        scene.detect_collisions()
        assert scene.links_penetrating_object(probe, 0.0) == [-1]  # the base moved in
    finally:
        p.removeBody(probe, physicsClientId=scene.client)


def test_an_ignored_link_and_hand_link_make_no_contact(scene: Scene) -> None:
    scene.restore()
    palm, _ = scene.hand.palm_pose()
    probe = _probe(scene, np.asarray(palm), [np.asarray(palm)])
    try:
        scene.detect_collisions()
        rows = p.getContactPoints(bodyA=probe, bodyB=scene.hand.body, linkIndexA=0,
                                  linkIndexB=-1, physicsClientId=scene.client)
        assert rows  # the cube sits inside the palm
        scene.ignore_collision(probe, 0, -1)
        scene.detect_collisions()
        assert not p.getContactPoints(bodyA=probe, bodyB=scene.hand.body, linkIndexA=0,
                                      linkIndexB=-1, physicsClientId=scene.client)
        # the base, not named, still touches the palm
        assert p.getContactPoints(bodyA=probe, bodyB=scene.hand.body, linkIndexA=-1,
                                  linkIndexB=-1, physicsClientId=scene.client)
    finally:
        p.removeBody(probe, physicsClientId=scene.client)


def test_the_object_touches_the_table_it_rests_on_and_the_hand_it_is_dropped_in(
        scene: Scene) -> None:
    scene.restore()
    scene.step()
    assert scene.object_touches_table() and not scene.object_touches_hand()
    palm, _ = scene.hand.palm_pose()
    p.resetBasePositionAndOrientation(scene.object, list(palm), IDENTITY,
                                      physicsClientId=scene.client)
    scene.step()
    assert scene.object_touches_hand() and not scene.object_touches_table()
