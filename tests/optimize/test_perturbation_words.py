"""How the check names its perturbation: a sliding finger's joint error in millimetres too."""

from __future__ import annotations

import numpy as np

from graspbo.optimize.robustness import describe_perturbation
from graspbo.robots import DescribedHand, describe_robot
from graspbo.sim.hand.spec import HandSpec
from graspbo.world import PerturbationSpec


def test_a_turning_hand_is_described_in_degrees_only() -> None:
    spec = PerturbationSpec()
    text = describe_perturbation(spec, HandSpec().joint_error_scale)
    assert text == describe_perturbation(spec)
    assert f"{np.degrees(spec.joint_error):.1f} deg" in text and "sliding" not in text


def test_a_sliding_finger_s_error_is_its_arc_at_the_finger_length() -> None:
    spec = PerturbationSpec()
    hand = DescribedHand.from_description(describe_robot("panda"))
    text = describe_perturbation(spec, hand.joint_error_scale)
    millimetres = 1e3 * spec.joint_error * hand.finger_length
    assert f"({millimetres:.1f} mm on a sliding finger)" in text
