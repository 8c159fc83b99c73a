"""The paper's search heuristics and the collision-penalty baseline they replace.

- Approximation Reward ``AR(n_j) = exp(-decay n_j)`` for ``n_j > 0`` hand links colliding with
  the object at the sampled pose, else 0: a graded reward for getting close to the object.
- Contact Reward ``CR(n_c) = 1 - exp(-decay n_c)`` for ``n_c`` fingertip contacts.
- Collision Penalty (Castanheira et al., IROS 2018): a colliding grasp is not scored by its
  metric but receives the fixed value :data:`COLLISION_PENALTY`.

The paper uses ``decay = lambda = 0.1``.
"""

from __future__ import annotations

import math

#: Default decay rate lambda of AR and CR (the paper's value).
DEFAULT_DECAY = 0.1

#: Outcome of a colliding grasp under the Collision Penalty baseline. Castanheira et al. (2018)
#: give a colliding query a fixed outcome below the metric's range instead of evaluating it; the
#: constant is not stated in the material available to us. -0.1 is used: it lies just below the
#: normalized metric range [0, 1], and its magnitude equals the largest collision term of the
#: paper's alternative (alpha * AR with alpha = 0.1, AR <= 1), so y_CP and y_AR differ only in
#: the sign and grading of the collision term.
COLLISION_PENALTY = -0.1


def _check_count(count: int, name: str) -> int:
    if isinstance(count, bool) or not isinstance(count, int) or count < 0:
        raise ValueError(f"{name} must be a non-negative integer, got {count!r}")
    return count


def _check_decay(decay: float) -> float:
    if not math.isfinite(decay) or decay <= 0.0:
        raise ValueError(f"decay must be finite and positive, got {decay}")
    return float(decay)


def approximation_reward(n_links: int, decay: float = DEFAULT_DECAY) -> float:
    """AR: ``exp(-decay n_links)`` if ``n_links > 0`` hand links collide with the object, else 0."""
    n_links = _check_count(n_links, "n_links")
    decay = _check_decay(decay)
    return math.exp(-decay * n_links) if n_links > 0 else 0.0


def contact_reward(n_contacts: int, decay: float = DEFAULT_DECAY) -> float:
    """CR: ``1 - exp(-decay n_contacts)`` for ``n_contacts`` fingertip contacts."""
    n_contacts = _check_count(n_contacts, "n_contacts")
    return -math.expm1(-_check_decay(decay) * n_contacts)


def collision_penalty(n_links: int) -> float:
    """CP: :data:`COLLISION_PENALTY` for a colliding grasp (``n_links > 0``), else 0."""
    return COLLISION_PENALTY if _check_count(n_links, "n_links") > 0 else 0.0
