"""The hands a simulated world can hold: the generated CLASH or a hand read from a description.

Both answer the same questions (joints, fingers, pads, the closing law's stiffness, efforts,
inertias and postures, the palm, the finger length), so the scene, the closing, the contacts,
the taxels, the references and the perturbed world are written once over :data:`HandModel`.
"""

from __future__ import annotations

from typing import TypeAlias

import numpy as np

from graspbo.robots.hand import DescribedHand
from graspbo.sim.hand.spec import HandSpec

HandModel: TypeAlias = HandSpec | DescribedHand


def joint_coupling(hand: HandModel) -> np.ndarray | None:
    """``hand``'s :attr:`~graspbo.robots.hand.DescribedHand.joint_coupling` when some of its
    joints follow others, else ``None`` (every joint driven): what an outcome records."""
    return hand.joint_coupling if hand.couplings else None


__all__ = ["DescribedHand", "HandModel", "HandSpec", "joint_coupling"]
