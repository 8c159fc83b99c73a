"""Offscreen pictures of the MuJoCo scene: two views of the hand and the object, side by side.

MuJoCo's renderer needs an OpenGL backend: EGL (this package's default, ``MUJOCO_GL=egl``) or
OSMesa. Where none can be started, :func:`render_scene` raises :class:`RenderUnavailable`, one
exception the caller can test for; nothing else depends on pictures.
"""

from __future__ import annotations

import mujoco
import numpy as np

from graspbo.engines.mujoco.mjcf import TAXEL_GROUP
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.sim.render import encode_png

#: Azimuths of the two views, degrees, and their common elevation.
AZIMUTHS, ELEVATION = (45.0, 135.0), -30.0
#: Camera distance in object-and-hand extents.
DISTANCE_FACTOR = 1.8


class RenderUnavailable(RuntimeError):
    """No OpenGL backend for MuJoCo's offscreen renderer could be started here."""


def _camera(scene: MujocoScene, azimuth: float) -> mujoco.MjvCamera:
    data = scene.data
    points = np.vstack([scene.object_surface_points(), data.xpos[scene.link_bodies],
                        data.xpos[scene.palm_body][None]])
    low, high = points.min(axis=0), points.max(axis=0)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = (low + high) / 2.0
    camera.distance = DISTANCE_FACTOR * float(np.linalg.norm(high - low)) + 0.05
    camera.azimuth, camera.elevation = azimuth, ELEVATION
    return camera


def render_scene(scene: MujocoScene, *, width: int, height: int) -> bytes:
    """PNG (``height`` x ``width``) of two views of the scene as it is, taxels drawn.

    Raises
    ------
    RenderUnavailable
        MuJoCo's renderer could not start an OpenGL context.
    """
    half = max(1, width // 2)
    try:
        renderer = mujoco.Renderer(scene.model, height, half)
    except Exception as error:  # the backends raise ImportError, RuntimeError or GL errors
        raise RenderUnavailable(
            f"MuJoCo cannot render here ({error}); it needs EGL or OSMesa "
            "(Debian: apt-get install libegl1, or libosmesa6 with MUJOCO_GL=osmesa)") from None
    options = mujoco.MjvOption()
    options.sitegroup[TAXEL_GROUP] = 1
    try:
        views = []
        for azimuth in AZIMUTHS:
            renderer.update_scene(scene.data, camera=_camera(scene, azimuth),
                                  scene_option=options)
            views.append(renderer.render())
    finally:
        renderer.close()
    return encode_png(np.concatenate(views, axis=1))


__all__ = ["RenderUnavailable", "render_scene"]
