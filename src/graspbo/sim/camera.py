"""Cameras of the grasp pictures, as pure geometry: where they stand and where points land.

A picture frames its *subject*, the bounding sphere of the object's and the hand's boxes
together. Every candidate camera looks at the sphere's centre from far enough that the whole
sphere fits the narrower field of view, so it stands outside the object whatever its size; it
looks down at :data:`ELEVATION` at least, raised where needed to keep the eye above the table
top. The candidates stand at evenly spaced azimuths; :func:`pick_views` keeps those that see
most of the hand (the caller counts what each sees) and, among equals, look across the
approach axis rather than along it, where the palm hides the fingers.

The matrices are OpenGL's, the convention TinyRenderer takes, so :meth:`Camera.pixels` puts
a world point exactly where the renderer draws it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray

#: Vertical field of view of every view, degrees.
FIELD_OF_VIEW = 50.0
#: Share of the narrower field of view the subject's sphere spans.
FILL = 0.9
#: Lowest elevation of a view above the subject's centre, degrees: low enough to look under
#: the palm of a grasp from above, high enough to see the table as a plane.
ELEVATION = 20.0
#: Highest elevation, degrees (the view's up direction is world +z, undefined straight down).
MAX_ELEVATION = 80.0
#: Lowest eye height above the table top, metres.
TABLE_CLEARANCE = 0.02
#: Candidate azimuths around the subject.
AZIMUTHS = 8
#: Near clipping distance, metres.
NEAR = 0.01


def look_at(eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)) -> FloatArray:
    """OpenGL view matrix (4, 4), world to eye coordinates, of a camera at ``eye`` looking at
    ``target`` with ``up`` pointing up in the image (``up`` must not be along the view)."""
    eye_ = np.asarray(eye, dtype=float)
    forward = np.asarray(target, dtype=float) - eye_
    forward /= np.linalg.norm(forward)
    side = np.cross(forward, np.asarray(up, dtype=float))
    side /= np.linalg.norm(side)
    true_up = np.cross(side, forward)
    matrix = np.eye(4)
    matrix[0, :3], matrix[1, :3], matrix[2, :3] = side, true_up, -forward
    matrix[:3, 3] = -matrix[:3, :3] @ eye_
    return matrix


def perspective(fov: float, aspect: float, near: float, far: float) -> FloatArray:
    """OpenGL projection matrix (4, 4) of a vertical field of view ``fov`` degrees and
    ``aspect`` = width / height, clipping at ``near`` and ``far`` metres."""
    f = 1.0 / math.tan(math.radians(fov) / 2.0)
    matrix = np.zeros((4, 4))
    matrix[0, 0], matrix[1, 1] = f / aspect, f
    matrix[2, 2] = (far + near) / (near - far)
    matrix[2, 3] = 2.0 * far * near / (near - far)
    matrix[3, 2] = -1.0
    return matrix


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera looking at ``target`` from ``eye`` (world frame, metres), world +z up.

    ``aspect`` is the image's width / height, ``fov`` the vertical field of view in degrees;
    ``near`` and ``far`` bound the depth it draws.
    """

    eye: FloatArray
    target: FloatArray
    aspect: float
    far: float
    near: float = NEAR
    fov: float = FIELD_OF_VIEW

    def view_matrix(self) -> FloatArray:
        """World to eye coordinates, (4, 4)."""
        return look_at(self.eye, self.target)

    def projection_matrix(self) -> FloatArray:
        """Eye to clip coordinates, (4, 4)."""
        return perspective(self.fov, self.aspect, self.near, self.far)

    def gl_matrices(self) -> tuple[list[float], list[float]]:
        """View and projection matrices as PyBullet takes them: 16 floats, column by column."""
        return (self.view_matrix().T.ravel().tolist(),
                self.projection_matrix().T.ravel().tolist())

    def direction(self) -> FloatArray:
        """Unit vector from the target to the eye, (3,)."""
        offset = self.eye - self.target
        return offset / np.linalg.norm(offset)

    def pixels(self, points: ArrayLike, width: int, height: int) -> FloatArray:
        """Image coordinates (n, 2), column then row from the top-left corner, of world
        ``points`` (n, 3) in a ``width`` x ``height`` picture; NaN for points behind the eye."""
        world = np.asarray(points, dtype=float).reshape(-1, 3)
        homogeneous = np.column_stack([world, np.ones(len(world))])
        clip = homogeneous @ (self.projection_matrix() @ self.view_matrix()).T
        with np.errstate(divide="ignore", invalid="ignore"):
            ndc = clip[:, :2] / clip[:, 3:4]
        ndc[clip[:, 3] <= 0.0] = np.nan
        return np.column_stack([(ndc[:, 0] + 1.0) / 2.0 * width,
                                (1.0 - ndc[:, 1]) / 2.0 * height])


def framing_distance(radius: float, aspect: float, fov: float = FIELD_OF_VIEW) -> float:
    """Distance from a sphere's centre at which it spans :data:`FILL` of the narrower field
    of view (its tangent cone inside the view's), metres; always more than ``radius``."""
    vertical = math.radians(fov) / 2.0
    horizontal = math.atan(math.tan(vertical) * aspect)
    return radius / (FILL * math.sin(min(vertical, horizontal)))


def frame_subject(lower: ArrayLike, upper: ArrayLike, *, aspect: float, table_height: float,
                  azimuths: int = AZIMUTHS) -> list[Camera]:
    """Cameras at ``azimuths`` evenly spaced azimuths, each framing the whole bounding sphere
    of the box ``lower``-``upper`` (world, metres) and standing above ``table_height``.

    The elevation is :data:`ELEVATION`, raised where the eye would otherwise be less than
    :data:`TABLE_CLEARANCE` above the table top; where even :data:`MAX_ELEVATION` would not
    lift it that high, the cameras step back.
    """
    low, high = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    centre = (low + high) / 2.0
    radius = max(float(np.linalg.norm(high - low)) / 2.0, 1e-3)
    rise = table_height + TABLE_CLEARANCE - centre[2]  # lowest eye height over the centre
    highest = math.radians(MAX_ELEVATION)
    distance = max(framing_distance(radius, aspect), rise / math.sin(highest))
    elevation = max(math.radians(ELEVATION), math.asin(max(-1.0, rise / distance)))
    cameras = []
    for azimuth in np.arange(azimuths) * 2.0 * math.pi / azimuths:
        offset = distance * np.array([math.cos(elevation) * math.cos(azimuth),
                                      math.cos(elevation) * math.sin(azimuth),
                                      math.sin(elevation)])
        cameras.append(Camera(eye=centre + offset, target=centre, aspect=aspect,
                              far=distance + radius + 2.0 * distance))
    return cameras


def _azimuth(camera: Camera) -> float:
    offset = camera.eye - camera.target
    return math.atan2(offset[1], offset[0])


def pick_views(cameras: list[Camera], seen: ArrayLike, approach: ArrayLike, *, count: int = 2,
               separation: float = 90.0) -> list[Camera]:
    """The ``count`` best of ``cameras``, at least ``separation`` degrees of azimuth apart.

    Parameters
    ----------
    cameras : list of Camera
        The candidates (from :func:`frame_subject`).
    seen : array_like of int, shape (len(cameras),)
        How many points of the hand each candidate sees unhidden.
    approach : array_like, shape (3,)
        The palm's approach axis (world); a view along it has the palm in front of the fingers.

    Returns
    -------
    list of Camera
        Best first: most points seen, then the view most across the approach axis, then the
        candidates' order. Fewer than ``count`` when no other candidate is far enough apart.
    """
    counts = np.asarray(seen, dtype=int)
    if counts.shape != (len(cameras),):
        raise ValueError(f"need one count per camera, got {counts.shape} for {len(cameras)}")
    axis = np.asarray(approach, dtype=float)
    axis = axis / np.linalg.norm(axis)
    along = [abs(float(camera.direction() @ axis)) for camera in cameras]
    order = sorted(range(len(cameras)), key=lambda i: (-counts[i], round(along[i], 6), i))
    chosen: list[int] = []
    for i in order:
        gaps = [abs(math.remainder(_azimuth(cameras[i]) - _azimuth(cameras[j]), 2 * math.pi))
                for j in chosen]
        if all(math.degrees(gap) >= separation - 1e-6 for gap in gaps):
            chosen.append(i)
        if len(chosen) == count:
            break
    return [cameras[i] for i in chosen]


__all__ = ["Camera", "frame_subject", "framing_distance", "look_at", "perspective",
           "pick_views"]
