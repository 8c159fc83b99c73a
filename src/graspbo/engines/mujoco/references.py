"""The metric references of the MuJoCo world: the same computation as
:mod:`graspbo.sim.references`, on MuJoCo's geometry.

- The object's surface is sampled by rays from a sphere of twice its radius toward its centre
  of mass (:data:`graspbo.sim.references.SURFACE_RAYS` Fibonacci directions; what the rays hit
  first, so the face on the table is out of reach as for the hand), and
  :func:`graspbo.grasp.normalization.surface_triple_references` gives the best metrics of
  three-contact grasps on it.
- The hand's uniformity reference is the largest sigma_min / sigma_max of one pad contact's
  Jacobian over the first finger's joint grid (:data:`graspbo.sim.references.FINGER_GRID`
  values per joint of that finger, however many it has) and the taxel centres (a hand
  without taxels: the centre of the pad body's geoms).

Both need only the scene's geometry, so they agree with the PyBullet world's up to how each
engine represents the object's surface; they are kept by the executor, not cached on disk.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np

from graspbo.engines.mujoco.contacts import contact_jacobian
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.grasp.contact import Contact
from graspbo.grasp.metrics import uniformity
from graspbo.grasp.normalization import (
    DEFAULT_TRIPLES,
    MetricReferences,
    surface_triple_references,
)
from graspbo.sim.arm.capability_map import fibonacci_directions
from graspbo.sim.references import FINGER_GRID, SURFACE_RAYS
from graspbo.sim.tactile import TactileSpec


def sample_surface(scene: MujocoScene,
                   n_rays: int = SURFACE_RAYS) -> tuple[np.ndarray, np.ndarray]:
    """Points of the settled object's surface and their inward normals, world frame,
    shape (m, 3) each."""
    scene.restore()
    center = scene.object_center
    points, normals = [], []
    for direction in fibonacci_directions(n_rays):
        start = center + 2.0 * scene.torque_scale * direction
        distance, normal = scene.ray(start, center - start)
        if np.isfinite(distance):
            points.append(start + distance * (center - start))
            normals.append(-normal)
    return np.array(points).reshape(-1, 3), np.array(normals).reshape(-1, 3)


def finger_uniformity_reference(scene: MujocoScene, tactile: TactileSpec | None = None,
                                grid: int = FINGER_GRID) -> float:
    """Largest uniformity of a single pad contact over the first finger's joint range (it
    bounds the ``uni`` of every grasp of the hand), the finger's joints (one or more) on a
    grid of ``grid`` values each and the contact at every taxel centre, as
    :func:`graspbo.sim.references.finger_uniformity_reference` does; the scene is restored
    afterwards.

    A hand without taxels has its contact at the mean centre of the pad body's geoms: PyBullet's
    reference takes the pad link's origin, which on a hinged finger (the PR2 gripper's) lies
    on the hinge axis, as does its centre of mass, where the Jacobian is zero (PyBullet's
    rounding makes its ratio 1; here it would be 0, an invalid reference).
    """
    spec = scene.hand_spec
    link = spec.distal_links[0]
    body = scene.link_bodies[link]
    if spec.has_taxels:
        centres = (tactile or TactileSpec()).pad_taxels(spec, 0).reshape(-1, 3)
    else:
        centres = None  # no patch: the centre of the pad body's geoms (see the docstring)
    geoms = np.flatnonzero(scene.model.geom_bodyid == body)
    lower, upper = spec.lower_limits, spec.upper_limits
    joints = [j for j in range(spec.n_joints) if spec.link_finger(j) == 0]
    best = 0.0
    scene.restore()
    for values in itertools.product(*(np.linspace(lower[j], upper[j], grid) for j in joints)):
        angles = np.array(spec.preshape_angles, dtype=float)
        angles[joints] = values
        scene.reset_joints(angles)
        mujoco.mj_kinematics(scene.model, scene.data)
        mujoco.mj_comPos(scene.model, scene.data)
        rotation = scene.data.xmat[body].reshape(3, 3)
        points = (scene.data.geom_xpos[geoms].mean(axis=0, keepdims=True) if centres is None
                  else scene.data.xpos[body] + centres @ rotation.T)
        for point in points:
            contact = Contact(position=point, normal=np.array([0.0, 0.0, 1.0]), force=1.0,
                              finger=0, link=spec.link_name(link))
            best = max(best, uniformity(contact_jacobian(scene, [contact]), 1))
    scene.restore()
    return best


def mujoco_references(scene: MujocoScene, *, mu: float, edges: int,
                      n_triples: int = DEFAULT_TRIPLES) -> MetricReferences:
    """The metric references of the scene's object and hand.

    Raises
    ------
    ValueError
        The rays hit the object fewer than three times.
    """
    points, normals = sample_surface(scene)
    if len(points) < 3:
        raise ValueError(f"the rays hit the object {scene.parts.label!r} fewer than 3 times")
    best = surface_triple_references(points, normals, center=scene.object_center,
                                     torque_scale=scene.torque_scale, mu=mu, edges=edges,
                                     n_triples=n_triples)
    return MetricReferences(
        iso=best.iso, eps=best.eps, vol=best.vol, uni=finger_uniformity_reference(scene),
        sup=best.sup,
        source=(f"best of {n_triples} surface contact triples of {scene.parts.label} "
                f"({len(points)} ray hits in MuJoCo; mu {mu}, {edges} cone edges); uni: the "
                "hand's single-finger kinematic maximum"),
    )


__all__ = ["finger_uniformity_reference", "mujoco_references", "sample_surface"]
