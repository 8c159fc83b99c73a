"""The compliant closing law: closed-form torques, reference, and the wrapping behaviour."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.closing import ClosingLaw
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand_body import hold_palm, load_hand


def test_torques_are_clipped_pd() -> None:
    spec = HandSpec()
    law = ClosingLaw(spec, stiffness=0.5)
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.5, 1.5, spec.n_joints)
    qdot = rng.normal(0.0, 2.0, spec.n_joints)
    t = 0.1
    reference = law.reference(t)
    strength = np.array([f.strength for f in spec.fingers]).repeat(2)
    k = 0.5 * strength
    d = 2 * spec.damping_ratio * np.sqrt(k * spec.joint_inertias())
    limit = spec.torque_limit * strength
    expected = np.clip(k * (reference - q) - d * qdot, -limit, limit)
    np.testing.assert_allclose(law.torques(q, qdot, t), expected)
    assert np.all(np.abs(law.torques(q, 100 * qdot, t)) <= limit + 1e-12)


def test_reference_runs_from_preshape_to_target_at_closing_speed() -> None:
    spec = HandSpec(closing_speed=2.0)
    law = ClosingLaw(spec)
    np.testing.assert_allclose(law.reference(0.0), spec.preshape_angles)
    np.testing.assert_allclose(law.reference(law.closing_duration), spec.target_angles)
    np.testing.assert_allclose(law.reference(10.0), spec.target_angles)
    travel = np.abs(spec.target_angles - spec.preshape_angles).max()
    assert law.closing_duration == pytest.approx(travel / 2.0)
    speed = np.abs(law.reference(0.2) - law.reference(0.1)).max() / 0.1
    assert speed == pytest.approx(2.0)


def test_thumb_is_twice_as_strong() -> None:
    law = ClosingLaw(HandSpec())
    assert law.torque_limit[4] == pytest.approx(2 * law.torque_limit[0])
    assert law.k[5] == pytest.approx(2 * law.k[1])


def test_stiffness_must_be_positive() -> None:
    with pytest.raises(ValueError, match="stiffness"):
        ClosingLaw(HandSpec(), stiffness=-1.0)


def _close_freely(spec: HandSpec, block_proximal: bool) -> np.ndarray:
    client = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, 0, physicsClientId=client)  # no sag: the springs alone
        p.setPhysicsEngineParameter(numSolverIterations=50, physicsClientId=client)
        hand = load_hand(client, spec, np.array([0, 0, 1.0]), np.array([0, 0, 0, 1.0]))
        hold_palm(hand, np.array([0, 0, 1.0]), np.array([0, 0, 0, 1.0]))
        if block_proximal:
            # A static block in front of finger0's proximal phalanx, just inside its sweep.
            shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.005, 0.01, 0.01],
                                           physicsClientId=client)
            p.createMultiBody(0.0, shape, -1, [0.022, 0.0225, 1.02], physicsClientId=client)
            p.setCollisionFilterPair(hand.body, -1, -1, -1, 0, physicsClientId=client)
        law = ClosingLaw(spec)
        for step in range(480):
            law.apply(hand, step / 240.0)
            p.stepSimulation(physicsClientId=client)
        return hand.joint_angles()
    finally:
        p.disconnect(client)


def test_free_fingers_reach_the_target_and_a_blocked_finger_wraps() -> None:
    spec = HandSpec()
    free = _close_freely(spec, block_proximal=False)
    np.testing.assert_allclose(free, spec.target_angles, atol=0.05)
    blocked = _close_freely(spec, block_proximal=True)
    # The proximal joint is stopped well short of its target, the distal joint still closes.
    assert blocked[0] < spec.target_angles[0] - 0.5
    assert blocked[1] > spec.target_angles[1] - 0.1
    np.testing.assert_allclose(blocked[2:], spec.target_angles[2:], atol=0.05)
