"""Headless pictures of a grasp: two TinyRenderer views side by side, the contacts ringed, PNG.

TinyRenderer is PyBullet's software rasteriser; it works without a display (the OpenGL
renderer returns blank images there). Metrics never depend on rendering. The views are chosen
among :func:`graspbo.sim.camera.frame_subject`'s candidates by how many points of the hand
(finger links and contacts) each sees: a point is seen when the ray from the eye meets nothing
more than :data:`SEEN_TOLERANCE` before it.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.camera import Camera, frame_subject, pick_views

#: How far before a point of the hand a ray may meet a surface with the point still seen,
#: metres: a finger link's own half thickness, or the fingertip over its contact.
SEEN_TOLERANCE = 0.015
#: Colour of the contact rings (a magenta the scene does not use).
MARKER_COLOR = (255, 0, 200)
#: Index of the hit position in a ``rayTestBatch`` row.
_HIT_POSITION = 3


def encode_png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an 8-bit RGB image of shape (height, width, 3)."""
    image = np.ascontiguousarray(rgb, dtype=np.uint8)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"expected an (height, width, 3) image, got shape {image.shape}")
    height, width, _ = image.shape
    rows = np.concatenate([np.zeros((height, 1), dtype=np.uint8), image.reshape(height, -1)],
                          axis=1)

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b""))


def snapshot(client: int, camera: Camera, *, width: int, height: int) -> np.ndarray:
    """The RGB image (height, width, 3) of the scene as ``camera`` sees it."""
    view, projection = camera.gl_matrices()
    _, _, pixels, _, _ = p.getCameraImage(width, height, view, projection,
                                          renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.reshape(np.asarray(pixels, dtype=np.uint8), (height, width, 4))[..., :3]


def seen_counts(client: int, cameras: list[Camera], points: ArrayLike) -> np.ndarray:
    """How many of ``points`` (n, 3) each camera sees unhidden (one ray per point)."""
    targets = np.asarray(points, dtype=float).reshape(-1, 3)
    if len(targets) == 0:
        return np.zeros(len(cameras), dtype=int)
    counts = []
    for camera in cameras:
        rows = p.rayTestBatch([camera.eye.tolist()] * len(targets), targets.tolist(),
                              physicsClientId=client)
        hits = np.array([row[_HIT_POSITION] if row[0] >= 0 else target
                         for row, target in zip(rows, targets, strict=True)])
        counts.append(int(np.sum(np.linalg.norm(hits - targets, axis=1) <= SEEN_TOLERANCE)))
    return np.array(counts, dtype=int)


def draw_rings(rgb: np.ndarray, pixels: FloatArray, radius: int) -> np.ndarray:
    """A copy of ``rgb`` with a ring of :data:`MARKER_COLOR`, ``radius`` pixels, two pixels
    wide, around each of ``pixels`` (n, 2: column, row); NaN pixels are skipped."""
    image = rgb.copy()
    rows, columns = np.mgrid[0:image.shape[0], 0:image.shape[1]]
    for column, row in pixels[np.all(np.isfinite(pixels), axis=1)]:
        distance = np.hypot(columns - column, rows - row)
        image[(distance <= radius) & (distance > radius - 2.0)] = MARKER_COLOR
    return image


def render_grasp(client: int, subject: tuple[ArrayLike, ArrayLike], *, approach: ArrayLike,
                 hand_points: ArrayLike, contacts: ArrayLike, table_height: float,
                 width: int = 320, height: int = 240) -> bytes:
    """PNG of the two best views of the scene as it is, side by side (width doubled).

    Parameters
    ----------
    subject : (lower, upper)
        World box every view shows whole (the object's and the hand's boxes together).
    approach : array_like, shape (3,)
        The palm's approach axis (views across it are preferred).
    hand_points : array_like, shape (n, 3)
        Points of the hand the views should see (finger links, contacts).
    contacts : array_like, shape (k, 3)
        The contacts to ring.
    table_height : float
        World z of the table top, which every eye stays above.
    width, height : int
        Pixels of one view.
    """
    if width < 16 or height < 16:
        raise ValueError(f"image must be at least 16x16 pixels per view, got {width}x{height}")
    cameras = frame_subject(*subject, aspect=width / height, table_height=table_height)
    views = pick_views(cameras, seen_counts(client, cameras, hand_points), approach)
    marks = np.asarray(contacts, dtype=float).reshape(-1, 3)
    radius = max(4, min(width, height) // 40)
    images = [draw_rings(snapshot(client, camera, width=width, height=height),
                         camera.pixels(marks, width, height), radius) for camera in views]
    return encode_png(np.concatenate(images, axis=1))
