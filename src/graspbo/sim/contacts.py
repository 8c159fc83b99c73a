"""Hand-object contacts read from PyBullet (as the engine-neutral
:class:`~graspbo.sim.contact_average.ContactPoint`), averaged over settled steps, and their
Jacobians."""

from __future__ import annotations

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
from graspbo.sim.contact_average import MIN_CONTACT_FORCE, ContactAverage, ContactPoint
from graspbo.sim.hand_body import HandBody
from graspbo.transforms import quaternion_to_matrix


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


class ContactAccumulator(ContactAverage):
    """The contact average of :class:`~graspbo.sim.contact_average.ContactAverage`, read by
    the hand body whose links it averaged."""

    def contacts(self, hand: HandBody, links: tuple[int, ...] | None = None,
                 min_force: float = MIN_CONTACT_FORCE) -> list[Contact]:
        """One averaged contact per link (in ``links`` if given, sorted by link index)."""
        return self.link_contacts(hand.spec, links, min_force)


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
