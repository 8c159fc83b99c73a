"""Raw hand-object contact points and their average over settled steps, for any engine.

Each engine reads its contacts into :class:`ContactPoint` records (hand link index of the hand
spec, normal into the object, normal force, friction force on the object);
:class:`ContactAverage` turns the points of several steps into one contact per hand link, so
the averaging the metrics and the taxels see is the same in every engine.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspbo.grasp.contact import Contact
from graspbo.sim.hand.spec import HandSpec

#: Contacts whose (averaged) normal force is below this are ignored, newtons: engines list
#: touching points with zero force.
MIN_CONTACT_FORCE = 0.05


@dataclass(frozen=True)
class ContactPoint:
    """One raw contact point between a hand link and the object (world frame).

    ``link`` is the hand spec's link index (-1 for the palm); ``normal`` points into the
    object; ``friction`` is the lateral friction force vector acting on the object at the
    point.
    """

    link: int
    position_on_object: np.ndarray
    position_on_hand: np.ndarray
    normal: np.ndarray
    force: float
    friction: np.ndarray


@dataclass
class ContactAverage:
    """Averages the contacts of each hand link over several steps.

    Each link's contact is the force-weighted mean point and normal of its raw points, with
    the mean over steps of their summed normal force; averaging over steps smooths the
    step-to-step noise of the engines' contact forces. The raw points of every step are kept
    for the tactile model.
    """

    n_steps: int = 0
    force: dict[int, float] = field(default_factory=dict)
    weighted_position: dict[int, np.ndarray] = field(default_factory=dict)
    weighted_normal: dict[int, np.ndarray] = field(default_factory=dict)
    samples: list[list[ContactPoint]] = field(default_factory=list)

    def add(self, points: list[ContactPoint]) -> None:
        """Add one step's raw points."""
        self.n_steps += 1
        self.samples.append(points)
        for point in points:
            if point.force <= 0.0:
                continue
            link = point.link
            self.force[link] = self.force.get(link, 0.0) + point.force
            self.weighted_position[link] = (
                self.weighted_position.get(link, 0.0) + point.force * point.position_on_object
            )
            self.weighted_normal[link] = (
                self.weighted_normal.get(link, 0.0) + point.force * point.normal
            )

    def link_contacts(self, spec: HandSpec, links: tuple[int, ...] | None = None,
                      min_force: float = MIN_CONTACT_FORCE) -> list[Contact]:
        """One averaged contact per link of ``spec`` (in ``links`` if given, sorted by link
        index); links whose mean force is below ``min_force``, or whose weighted normals
        cancel, are left out."""
        result = []
        for link in sorted(self.force):
            if links is not None and link not in links:
                continue
            total = self.force[link]
            mean_force = total / max(self.n_steps, 1)
            normal = self.weighted_normal[link]
            if mean_force < min_force or np.linalg.norm(normal) < 1e-9 * total:
                continue
            result.append(Contact(
                position=self.weighted_position[link] / total,
                normal=normal,
                force=mean_force,
                finger=spec.link_finger(link),
                link=spec.link_name(link),
            ))
        return result


__all__ = ["MIN_CONTACT_FORCE", "ContactAverage", "ContactPoint"]
