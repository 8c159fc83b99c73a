"""The taxel model on synthetic contact points placed on a loaded hand's fingertip pads."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.contacts import ContactPoint
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand_body import HandBody, load_hand
from graspbo.sim.tactile import TactileSensor, TactileSpec


@pytest.fixture()
def hand():
    client = p.connect(p.DIRECT)
    orientation = np.array(p.getQuaternionFromEuler([0.4, -0.3, 1.1]))
    body = load_hand(client, HandSpec(), np.array([0.1, -0.2, 0.4]), orientation)
    body.reset_joints(np.array([0.3, 0.5, 0.2, 0.1, 0.6, 0.4]))
    yield body
    p.disconnect(client)


def _pad_point(hand: HandBody, link: int, local: np.ndarray, force: float,
               shear: tuple[float, float] = (0.0, 0.0)) -> ContactPoint:
    state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                           physicsClientId=hand.client)
    rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
    world = np.array(state[4]) + rotation @ local
    pad_normal = rotation @ np.array([-1.0, 0.0, 0.0])  # into the object
    # Friction force on the object, along the pad's width (link y) and length (link z).
    friction = rotation @ np.array([0.0, -shear[0], -shear[1]])
    return ContactPoint(link=link, position_on_object=world, position_on_hand=world,
                        normal=pad_normal, force=force, friction=friction)


def test_pad_point_deposits_its_force_and_shear(hand: HandBody) -> None:
    sensor = TactileSensor(TactileSpec(), hand.spec)
    link = hand.spec.distal_links[1]
    local = np.array([-hand.spec.finger_thickness / 2, 0.003, 0.030])
    point = _pad_point(hand, link, local, force=1.7, shear=(0.2, -0.1))
    readings = sensor.ideal_readings(hand, [[point]])
    assert readings.shape == (3, 4, 4, 3)
    np.testing.assert_allclose(readings[1].reshape(-1, 3).sum(axis=0), [0.2, -0.1, 1.7])
    assert np.all(readings[[0, 2]] == 0.0)
    # The largest share lands on the taxel nearest to the point.
    centers = sensor.centers
    nearest = np.unravel_index(
        np.argmin(np.linalg.norm(centers[..., 1:] - local[1:], axis=-1)), (4, 4))
    assert np.unravel_index(np.argmax(readings[1, ..., 2]), (4, 4)) == nearest


def test_points_off_the_pad_are_not_sensed(hand: HandBody) -> None:
    sensor = TactileSensor(TactileSpec(), hand.spec)
    link = hand.spec.distal_links[0]
    t = hand.spec.finger_thickness
    back = _pad_point(hand, link, np.array([t / 2, 0.0, 0.03]), force=2.0)
    near_joint = _pad_point(hand, link, np.array([-t / 2, 0.0, 0.002]), force=2.0)
    assert np.all(sensor.ideal_readings(hand, [[back, near_joint]]) == 0.0)


def test_saturation_threshold_and_noise(hand: HandBody) -> None:
    spec = TactileSpec(noise_std=0.02, threshold=0.1, saturation=3.0)
    sensor = TactileSensor(spec, hand.spec)
    ideal = np.zeros((3, 4, 4, 3))
    ideal[0, 1, 1] = [0.5, -4.0, 10.0]
    ideal[0, 2, 2, 2] = 0.05  # below threshold
    sensed = sensor.sense(ideal, np.random.default_rng(0))
    np.testing.assert_allclose(sensed[0, 1, 1], [0.5, -3.0, 3.0], atol=0.1)
    assert np.all(sensed[0, 2, 2] == 0.0)
    assert np.abs(sensed).max() <= 3.0
    again = sensor.sense(ideal, np.random.default_rng(0))
    np.testing.assert_array_equal(sensed, again)
    # Noise statistics on a loaded taxel: sample std matches the spec.
    loaded = np.zeros((3, 4, 4, 3))
    loaded[..., 2] = 1.0
    samples = sensor.sense(loaded, np.random.default_rng(1))[..., 2]
    assert np.std(samples) == pytest.approx(0.02, rel=0.3)


def test_reconstructed_contact_lies_on_the_pad_at_the_load_centroid(hand: HandBody) -> None:
    sensor = TactileSensor(TactileSpec(noise_std=0.0, threshold=0.0), hand.spec)
    link = hand.spec.distal_links[2]
    local = np.array([-hand.spec.finger_thickness / 2, -0.002, 0.028])
    point = _pad_point(hand, link, local, force=1.2)
    taxels = sensor.sense(sensor.ideal_readings(hand, [[point]]), np.random.default_rng(0))
    (contact,) = sensor.contacts(hand, taxels)
    assert contact.finger == 2 and contact.link == "thumb_distal"
    assert contact.force == pytest.approx(1.2, abs=1e-9)
    np.testing.assert_allclose(contact.normal, point.normal, atol=1e-9)
    # The kernel is symmetric, so the centroid is the point up to the grid's edge effects.
    assert np.linalg.norm(contact.position - point.position_on_hand) < 0.004
