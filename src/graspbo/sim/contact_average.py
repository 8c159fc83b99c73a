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
from graspbo.sim.hand.model import HandModel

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

    def link_contacts(self, spec: HandModel, links: tuple[int, ...] | None = None,
                      min_force: float = MIN_CONTACT_FORCE) -> list[Contact]:
        """One averaged contact per link of ``spec`` (in ``links`` if given, sorted by link
        index); links whose mean force is below ``min_force``, or whose weighted normals
        cancel, are left out.

        A hand whose ``contact_cell`` is set (a described hand's flat pads) gets one contact
        per link and cell of that size on the object instead (:meth:`_cell_sums`): a pad
        pressed along a line or a patch resists torsion, which one point contact per pad
        would not say.
        """
        cell = spec.contact_cell
        sums: dict[tuple[int, tuple[int, ...]], tuple[float, np.ndarray, np.ndarray]]
        if cell is None:
            sums = {(link, ()): (self.force[link], self.weighted_position[link],
                                 self.weighted_normal[link]) for link in sorted(self.force)}
        else:
            sums = self._cell_sums(cell)
        result = []
        for (link, _), (total, weighted_position, normal) in sums.items():
            if links is not None and link not in links:
                continue
            mean_force = total / max(self.n_steps, 1)
            if mean_force < min_force or np.linalg.norm(normal) < 1e-9 * total:
                continue
            result.append(Contact(
                position=weighted_position / total,
                normal=normal,
                force=mean_force,
                finger=spec.link_finger(link),
                link=spec.link_name(link),
                patch_radius=spec.patch_radius,
            ))
        return result

    def _cell_sums(self, cell: float) -> dict[tuple[int, tuple[int, ...]],
                                              tuple[float, np.ndarray, np.ndarray]]:
        """Summed force, force-weighted position and normal of the raw points of every step,
        by link and by cube of edge ``cell`` (metres) on the object, sorted."""
        sums: dict[tuple[int, tuple[int, ...]], tuple[float, np.ndarray, np.ndarray]] = {}
        for points in self.samples:
            for point in points:
                if point.force <= 0.0:
                    continue
                key = (point.link,
                       tuple(int(v) for v in np.floor(point.position_on_object / cell)))
                force, position, normal = sums.get(key, (0.0, np.zeros(3), np.zeros(3)))
                sums[key] = (force + point.force,
                             position + point.force * point.position_on_object,
                             normal + point.force * point.normal)
        return dict(sorted(sums.items()))


__all__ = ["MIN_CONTACT_FORCE", "ContactAverage", "ContactPoint"]
