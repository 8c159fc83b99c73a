"""The fingertip taxels in MuJoCo: the sensor model of :mod:`graspbo.sim.tactile` on MuJoCo's
contact forces, and the contacts rebuilt from the readings by the one taxel rule.

Each contact point on a distal pad loads the taxels through the sensor's skin kernel
(:meth:`graspbo.sim.tactile.TactileSensor.pad_weights`), with the force the object exerts on
the pad (normal and friction) read in the pad's frame as (x, y) shear and z normal; noise,
saturation and threshold are the sensor's (:meth:`~graspbo.sim.tactile.TactileSensor.sense`);
the contacts come back through :func:`graspbo.grasp.taxels.patch_force`.
"""

from __future__ import annotations

import numpy as np

from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.grasp.contact import Contact
from graspbo.grasp.taxels import patch_force
from graspbo.sim.contacts import ContactPoint
from graspbo.sim.tactile import TactileSensor


def _distal_frames(scene: MujocoScene) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """World position and rotation of each distal link's taxel patch frame, by hand link
    index: the link's own frame (CLASH), or a described hand's patch frame in it."""
    data = scene.data
    spec = scene.hand_spec
    frames = {}
    for finger, link in enumerate(spec.distal_links):
        origin = data.xpos[scene.link_bodies[link]].copy()
        rotation = data.xmat[scene.link_bodies[link]].reshape(3, 3).copy()
        patches = getattr(spec, "pad_frames", None)
        if patches is not None:
            patch = patches[finger]
            origin, rotation = origin + rotation @ patch[:3, 3], rotation @ patch[:3, :3]
        frames[link] = (origin, rotation)
    return frames


def ideal_readings(scene: MujocoScene, sensor: TactileSensor,
                   samples: list[list[ContactPoint]]) -> np.ndarray:
    """Noise-free taxel readings averaged over the steps of contact points ``samples``: the
    sensor's one rule (:meth:`graspbo.sim.tactile.TactileSensor.readings_in`) on the MuJoCo
    hand's distal link frames."""
    return sensor.readings_in(_distal_frames(scene) if samples else {}, samples)


def taxel_contacts(scene: MujocoScene, sensor: TactileSensor,
                   taxels: np.ndarray) -> list[Contact]:
    """One contact per fingertip (per block of a flat pad:
    :meth:`graspbo.sim.tactile.TactileSensor.blocks`) with active taxels, from the readings
    alone (:func:`graspbo.grasp.taxels.patch_force`, as
    :meth:`graspbo.sim.tactile.TactileSensor.contacts` does in PyBullet)."""
    frames = _distal_frames(scene)
    result = []
    for finger, link in enumerate(scene.hand_spec.distal_links):
        origin, rotation = frames[link]
        for rows, cols in sensor.blocks():
            measured = patch_force(taxels[finger][rows, cols], sensor.centers[rows, cols],
                                   sensor.spec.threshold)
            if measured is None:
                continue
            shear_x, shear_y, normal = measured.resultant
            result.append(Contact(position=origin + rotation @ measured.centroid,
                                  normal=-(rotation @ np.array([normal, shear_x, shear_y])),
                                  force=measured.force, finger=finger,
                                  link=scene.hand_spec.link_name(link),
                                  patch_radius=scene.hand_spec.patch_radius))
    return result


__all__ = ["ideal_readings", "taxel_contacts"]
