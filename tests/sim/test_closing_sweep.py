"""The free closing path the gate sweeps: its ends, and its spacing against PyBullet's FK."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from graspbo.robots import DescribedHand, describe_robot
from graspbo.sim.closing_sweep import SWEEP_RESOLUTION, closing_path
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand_body import load_hand


@pytest.fixture()
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


PANDA = DescribedHand.from_description(describe_robot("panda"))


@pytest.mark.parametrize("hand", [HandSpec(), HandSpec(preshape=(-0.2, 0.3)), PANDA],
                         ids=["clash", "clash-preshape", "panda"])
def test_the_path_runs_from_the_preshape_to_the_target_within_the_limits(hand) -> None:
    path = closing_path(hand)
    np.testing.assert_allclose(path[0], hand.preshape_angles)
    np.testing.assert_allclose(path[-1], np.clip(hand.target_angles, hand.lower_limits,
                                                 hand.upper_limits))
    assert np.all(path >= hand.lower_limits - 1e-12) and np.all(path <= hand.upper_limits + 1e-12)
    steps = np.diff(path, axis=0)
    # evenly spaced, every joint moving one way
    np.testing.assert_allclose(steps, np.broadcast_to(steps[0], steps.shape), atol=1e-12)


def test_a_finer_resolution_samples_more_postures_and_a_bad_one_is_refused() -> None:
    coarse, fine = closing_path(HandSpec(), 0.01), closing_path(HandSpec(), 0.0025)
    assert len(fine) > 3 * (len(coarse) - 1)
    with pytest.raises(ValueError, match="resolution"):
        closing_path(HandSpec(), 0.0)


def test_no_point_of_a_finger_moves_more_than_the_resolution_between_postures(
        client: int) -> None:
    # PyBullet's forward kinematics of the generated hand, independent of the path's bound:
    # the fingertips (the points farthest from the joints) between consecutive postures.
    spec = HandSpec()
    hand = load_hand(client, spec, np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))

    def tips() -> np.ndarray:
        points = []
        for link in spec.distal_links:
            state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                                   physicsClientId=client)
            rotation = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            points.append(np.array(state[4]) + rotation @ [0.0, 0.0, spec.distal_length])
        return np.array(points)

    positions = []
    for angles in closing_path(spec):
        hand.reset_joints(angles)
        positions.append(tips())
    moves = np.linalg.norm(np.diff(np.array(positions), axis=0), axis=2)
    assert moves.max() <= SWEEP_RESOLUTION
    assert moves.max() > 0.3 * SWEEP_RESOLUTION  # not needlessly fine either
