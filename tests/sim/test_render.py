"""Grasp pictures in a real scene: the camera's pixels are the renderer's, the contact rings
land on the contacts, and what the palm hides counts as unseen."""

from __future__ import annotations

import itertools

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.camera import Camera, frame_subject
from graspbo.sim.executor import SimExecutor, top_grasp_pose
from graspbo.sim.render import MARKER_COLOR, draw_rings, seen_counts, snapshot

WIDTH, HEIGHT = 160, 120


@pytest.fixture(scope="module")
def drill(ycb_dir) -> SimExecutor:
    with SimExecutor.build("power_drill", ycb_dir=ycb_dir) as executor:
        yield executor


def _segmentation(client: int, camera: Camera) -> np.ndarray:
    view, projection = camera.gl_matrices()
    *_, segmentation = p.getCameraImage(WIDTH, HEIGHT, view, projection,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.reshape(np.asarray(segmentation), (HEIGHT, WIDTH))


def test_the_object_is_drawn_where_its_box_projects(drill: SimExecutor) -> None:
    drill.scene.restore()
    lower, upper = drill.object_bounds
    corners = np.array(list(itertools.product(*zip(lower, upper, strict=True))))
    for camera in frame_subject(lower, upper, aspect=WIDTH / HEIGHT, table_height=0.0):
        rows, columns = np.nonzero(_segmentation(drill.scene.client, camera)
                                   == drill.scene.object)
        assert rows.size > 100
        box = camera.pixels(corners, WIDTH, HEIGHT)
        assert columns.min() >= box[:, 0].min() - 2 and columns.max() <= box[:, 0].max() + 2
        assert rows.min() >= box[:, 1].min() - 2 and rows.max() <= box[:, 1].max() + 2


def test_contact_rings_are_drawn_on_the_contacts(drill: SimExecutor) -> None:
    outcome = drill.execute(top_grasp_pose(drill, gap=0.01))
    contacts = np.array([c.position for c in outcome.contacts])
    assert len(contacts) == 3
    scene = drill.scene
    lower, upper = drill.object_bounds
    bodies = {scene.object, scene.hand.body}
    for camera in frame_subject(lower, upper + np.array([0.0, 0.0, 0.05]), aspect=WIDTH / HEIGHT,
                                table_height=0.0):
        pixels = camera.pixels(contacts, WIDTH, HEIGHT)
        assert np.all((pixels >= 0) & (pixels < [WIDTH, HEIGHT]))
        mask = _segmentation(scene.client, camera)
        for column, row in np.round(pixels).astype(int):
            around = mask[max(row - 2, 0):row + 3, max(column - 2, 0):column + 3]
            assert bodies & set(around.ravel().tolist())
        image = draw_rings(snapshot(scene.client, camera, width=WIDTH, height=HEIGHT),
                           pixels, radius=4)
        ringed = np.all(image == MARKER_COLOR, axis=2)
        for column, row in pixels:
            near = np.hypot(*np.nonzero(ringed)[::-1] - np.array([[column], [row]]))
            assert np.any(near <= 4.5)


def test_a_finger_under_the_palm_is_unseen_from_above(drill: SimExecutor) -> None:
    pose = top_grasp_pose(drill, gap=0.01)
    drill.execute(pose)
    hand = drill.scene.hand
    tips = np.array([state[0] for state in p.getLinkStates(
        hand.body, list(hand.spec.distal_links), physicsClientId=hand.client)])
    above, side = (Camera(eye=pose.position + np.array(offset), target=pose.position,
                          aspect=1.0, far=2.0)
                   for offset in ([0.0, 0.001, 0.5], [0.0, -0.6, 0.1]))
    counts = seen_counts(drill.scene.client, [above, side], tips)
    assert counts[0] == 0 < counts[1]
