"""Hand-object contacts read from MuJoCo, averaged over settled steps, and their Jacobians.

A MuJoCo contact has its point midway between the two surfaces, its frame's first row the
normal from ``geom1`` toward ``geom2``, and :func:`mujoco.mj_contactForce` the force ``geom1``
exerts on ``geom2`` in that frame. Each is turned into the engine-neutral
:class:`graspbo.sim.contacts.ContactPoint` (hand link index of the hand spec, normal into the
object, normal force, friction force on the object), so the averaging and the taxels read the
same quantities as in PyBullet.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.grasp.contact import Contact
from graspbo.sim.contacts import MIN_CONTACT_FORCE, ContactPoint
from graspbo.sim.hand.spec import HandSpec


def read_contact_points(scene: MujocoScene) -> list[ContactPoint]:
    """Every current contact point between the hand and the object."""
    model, data = scene.model, scene.data
    points = []
    wrench = np.zeros(6)
    for index in range(data.ncon):
        contact = data.contact[index]
        first, second = int(contact.geom1), int(contact.geom2)
        if first in scene.hand_links and second in scene.object_geoms:
            sign, link = 1.0, scene.hand_links[first]
        elif second in scene.hand_links and first in scene.object_geoms:
            sign, link = -1.0, scene.hand_links[second]
        else:
            continue
        mujoco.mj_contactForce(model, data, index, wrench)
        frame = contact.frame.reshape(3, 3)
        normal = sign * frame[0]  # from the hand into the object
        on_object = sign * (frame.T @ wrench[:3])
        half = 0.5 * float(contact.dist) * normal
        points.append(ContactPoint(
            link=link,
            position_on_object=contact.pos + half,
            position_on_hand=contact.pos - half,
            normal=normal,
            force=float(wrench[0]),
            friction=on_object - wrench[0] * normal,
        ))
    return points


@dataclass
class ContactAverage:
    """Per hand link, the force-weighted mean point and normal of its contact points over
    several steps, with their mean total normal force (the averaging of the PyBullet side);
    the raw points of every step are kept for the taxels."""

    spec: HandSpec
    n_steps: int = 0
    force: dict[int, float] = field(default_factory=dict)
    position: dict[int, np.ndarray] = field(default_factory=dict)
    normal: dict[int, np.ndarray] = field(default_factory=dict)
    samples: list[list[ContactPoint]] = field(default_factory=list)

    def add(self, points: list[ContactPoint]) -> None:
        """Add one step's points."""
        self.n_steps += 1
        self.samples.append(points)
        for point in points:
            if point.force <= 0.0:
                continue
            link = point.link
            self.force[link] = self.force.get(link, 0.0) + point.force
            self.position[link] = (self.position.get(link, np.zeros(3))
                                   + point.force * point.position_on_object)
            self.normal[link] = self.normal.get(link, np.zeros(3)) + point.force * point.normal

    def contacts(self, links: tuple[int, ...] | None = None,
                 min_force: float = MIN_CONTACT_FORCE) -> list[Contact]:
        """One averaged contact per link (of ``links`` when given), in link order; links whose
        mean force is below ``min_force`` are left out."""
        result = []
        for link in sorted(self.force):
            total = self.force[link]
            if (links is not None and link not in links) or total / self.n_steps < min_force:
                continue
            result.append(Contact(position=self.position[link] / total,
                                  normal=self.normal[link], force=total / self.n_steps,
                                  finger=self.spec.link_finger(link),
                                  link=self.spec.link_name(link)))
        return result


def contact_jacobian(scene: MujocoScene, contacts: list[Contact]) -> np.ndarray | None:
    """World-frame position Jacobians of contact points w.r.t. the finger joints.

    Returns
    -------
    ndarray, shape (3k, n_joints), or None when there are no contacts
        Rows ``3i:3i+3`` map finger joint velocities to the velocity of contact ``i``'s point
        taken as fixed to its link (zero rows for the palm).
    """
    if not contacts:
        return None
    spec = scene.hand_spec
    jacobian = np.zeros((3, scene.model.nv))
    rows = []
    for contact in contacts:
        name = contact.link or "palm"
        if name == "palm":
            rows.append(np.zeros((3, spec.n_joints)))
            continue
        body = scene.link_bodies[spec.link_names.index(name)]
        mujoco.mj_jac(scene.model, scene.data, jacobian, None, contact.position, body)
        rows.append(jacobian[:, scene.joint_dofs].copy())
    return np.vstack(rows)


__all__ = ["ContactAverage", "contact_jacobian", "read_contact_points"]
