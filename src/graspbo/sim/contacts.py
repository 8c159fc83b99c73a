"""Hand-object contacts read from PyBullet, averaged over settled steps, and their Jacobians."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspbo.grasp.contact import Contact
from graspbo.sim.bullet import (
    CONTACT_FRICTION_1,
    CONTACT_FRICTION_2,
    CONTACT_FRICTION_DIR_1,
    CONTACT_FRICTION_DIR_2,
    CONTACT_LINK_A,
    CONTACT_NORMAL_FORCE,
    CONTACT_NORMAL_ON_B,
    CONTACT_POSITION_ON_A,
    CONTACT_POSITION_ON_B,
    LINK_FRAME_ORIENTATION,
    LINK_FRAME_POSITION,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.hand_body import HandBody
from graspbo.transforms import quaternion_to_matrix

#: Contacts whose (averaged) normal force is below this are ignored, newtons: PyBullet lists
#: touching points with zero force.
MIN_CONTACT_FORCE = 0.05


@dataclass(frozen=True)
class ContactPoint:
    """One raw PyBullet contact point between a hand link and the object (world frame).

    ``normal`` points into the object; ``friction`` is the lateral friction force vector
    acting on the object at the point.
    """

    link: int
    position_on_object: np.ndarray
    position_on_hand: np.ndarray
    normal: np.ndarray
    force: float
    friction: np.ndarray


def read_contact_points(hand: HandBody, obj: int) -> list[ContactPoint]:
    """Every current contact point between the hand and the object body."""
    points = []
    for row in p.getContactPoints(bodyA=hand.body, bodyB=obj, physicsClientId=hand.client):
        normal_on_object = np.array(row[CONTACT_NORMAL_ON_B])  # from the object toward the hand
        friction = (row[CONTACT_FRICTION_1] * np.array(row[CONTACT_FRICTION_DIR_1])
                    + row[CONTACT_FRICTION_2] * np.array(row[CONTACT_FRICTION_DIR_2]))
        points.append(ContactPoint(
            link=row[CONTACT_LINK_A],
            position_on_object=np.array(row[CONTACT_POSITION_ON_B]),
            position_on_hand=np.array(row[CONTACT_POSITION_ON_A]),
            normal=-normal_on_object,
            force=float(row[CONTACT_NORMAL_FORCE]),
            friction=friction,
        ))
    return points


@dataclass
class ContactAccumulator:
    """Averages the contacts of each hand link over several steps.

    Each link's contact is the force-weighted mean point and normal of its raw points, with
    the sum of their normal forces; averaging over steps smooths the step-to-step noise of
    PyBullet's contact forces. Raw points of every step are kept for the tactile model.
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

    def contacts(self, hand: HandBody, links: tuple[int, ...] | None = None,
                 min_force: float = MIN_CONTACT_FORCE) -> list[Contact]:
        """One averaged contact per link (in ``links`` if given, sorted by link index)."""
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
                finger=hand.spec.link_finger(link),
                link=hand.spec.link_name(link),
            ))
        return result


def link_index(hand: HandBody, name: str) -> int:
    """PyBullet link index of a hand link name (-1 for the palm)."""
    return -1 if name == "palm" else hand.spec.link_names.index(name)


def contact_jacobian(hand: HandBody, contacts: list[Contact]) -> np.ndarray | None:
    """World-frame position Jacobians of contact points w.r.t. the finger joints.

    Parameters
    ----------
    hand : HandBody
        The hand, in the configuration of the contacts.
    contacts : list of Contact
        Contacts whose ``link`` names a hand link; the point is taken as fixed to that link.

    Returns
    -------
    ndarray, shape (3k, n_joints), or None when there are no contacts
        Rows ``3i:3i+3`` map finger joint velocities to the velocity of contact ``i``'s point.
    """
    if not contacts:
        return None
    n_joints = hand.spec.n_joints
    q = hand.joint_angles().tolist()
    zeros = [0.0] * len(q)
    _, base_orientation = p.getBasePositionAndOrientation(hand.body, physicsClientId=hand.client)
    base_rotation = quaternion_to_matrix(base_orientation)
    rows = []
    for contact in contacts:
        link = link_index(hand, contact.link or "palm")
        if link < 0:
            rows.append(np.zeros((3, n_joints)))
            continue
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=hand.client)
        # Measured against finite differences: PyBullet 3.2.7 takes the point in the link's
        # URDF frame and returns the Jacobian in the base frame, with six base columns first
        # for a floating base. The point is moved into the link frame by PyBullet's transform
        # math, which is single precision: graspbo.transforms (double) would move the grasp
        # metrics built on this Jacobian by about 1e-7 and change the pinned reference runs.
        inverse_position, inverse_orientation = p.invertTransform(
            state[LINK_FRAME_POSITION], state[LINK_FRAME_ORIENTATION])
        local, _ = p.multiplyTransforms(inverse_position, inverse_orientation,
                                        contact.position.tolist(), [0.0, 0.0, 0.0, 1.0])
        linear, _ = p.calculateJacobian(hand.body, link, list(local), q, zeros, zeros,
                                        physicsClientId=hand.client)
        rows.append(base_rotation @ np.array(linear)[:, -n_joints:])
    return np.vstack(rows)
