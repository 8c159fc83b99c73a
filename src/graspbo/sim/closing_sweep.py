"""The free closing path of a hand: the postures its fingers pass through closing on nothing.

The closing law's reference travels in a straight line of joint space from the preshape to
the target (:meth:`graspbo.sim.closing.ClosingLaw.reference`), and fingers that touch nothing
follow it to the target or to their joint limits. A hand whose links stay farther than the
sampling's resolution from the object at every posture of that path cannot touch it, and
every objective scores such an execution 0 (no contact, no colliding link): the gated search
need not spend a trial on it. :func:`closing_path` samples the path finely enough that no
point of a finger moves more than the resolution from one posture to the next; each engine's
scene answers whether a posture comes within it of the object.
"""

from __future__ import annotations

import numpy as np

from graspbo.sim.hand.model import HandModel

#: Largest move of any point of a finger between two sampled postures of the closing path,
#: metres; also the distance within which a posture counts as reaching the object.
SWEEP_RESOLUTION = 0.005


def closing_path(hand: HandModel, resolution: float = SWEEP_RESOLUTION) -> np.ndarray:
    """Postures of the free closing, preshape first, shape ``(k, n_joints)``.

    The straight joint-space path from :attr:`preshape_angles` to :attr:`target_angles`
    clipped to the joint limits, at ``k`` evenly spaced fractions, ``k`` the smallest count
    with which no point of a finger moves more than ``resolution`` between two postures: a
    revolute joint turning by ``dq`` moves a point at most ``finger_length`` from its axis by
    ``finger_length * |dq|``, a prismatic joint by ``|dq|``, and a finger's joints add up.

    Raises
    ------
    ValueError
        ``resolution`` is not positive.
    """
    if not resolution > 0.0:
        raise ValueError(f"resolution must be positive, got {resolution}")
    start = np.asarray(hand.preshape_angles, dtype=float)
    end = np.clip(np.asarray(hand.target_angles, dtype=float), hand.lower_limits,
                  hand.upper_limits)
    lever = np.where(hand.revolute, hand.finger_length, 1.0)
    moves = np.abs(end - start) * lever
    fingers = [hand.link_finger(joint) for joint in range(len(start))]
    travel = max((float(sum(m for m, f in zip(moves, fingers, strict=True) if f == finger))
                  for finger in set(fingers)), default=0.0)
    count = max(2, int(np.ceil(travel / resolution - 1e-9)) + 1)
    fractions = np.linspace(0.0, 1.0, count)[:, None]
    path: np.ndarray = start + fractions * (end - start)
    return path


__all__ = ["SWEEP_RESOLUTION", "closing_path"]
