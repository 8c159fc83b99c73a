"""Hand-object contacts read from MuJoCo, and their Jacobians.

A MuJoCo contact has its point midway between the two surfaces, its frame's first row the
normal from ``geom1`` toward ``geom2``, and :func:`mujoco.mj_contactForce` the force ``geom1``
exerts on ``geom2`` in that frame. Each is turned into the engine-neutral
:class:`graspbo.sim.contact_average.ContactPoint` (hand link index of the hand spec, normal
into the object, normal force, friction force on the object), so the averaging
(:class:`graspbo.sim.contact_average.ContactAverage`) and the taxels read the same quantities
as in PyBullet.
"""

from __future__ import annotations

import mujoco
import numpy as np

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.grasp.contact import Contact
from graspbo.sim.contact_average import ContactPoint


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


__all__ = ["contact_jacobian", "read_contact_points"]
