"""Headless pictures of a grasp: two TinyRenderer views side by side, encoded as PNG.

TinyRenderer is PyBullet's software rasteriser; it works without a display (the OpenGL
renderer returns blank images there). Metrics never depend on rendering.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from graspbo.sim.bullet import pybullet as p

#: (yaw, pitch) in degrees of the two camera views.
VIEWS = ((45.0, -30.0), (135.0, -20.0))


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


def view(client: int, target: np.ndarray, yaw: float, pitch: float, *, width: int, height: int,
         distance: float = 0.45) -> np.ndarray:
    """One RGB view (height, width, 3) looking at ``target`` from ``yaw``/``pitch`` degrees."""
    view_matrix = p.computeViewMatrixFromYawPitchRoll(
        list(map(float, target)), distance, yaw, pitch, 0.0, 2, physicsClientId=client,
    )
    projection = p.computeProjectionMatrixFOV(50.0, width / height, 0.01, 5.0,
                                              physicsClientId=client)
    _, _, pixels, _, _ = p.getCameraImage(
        width, height, view_matrix, projection, renderer=p.ER_TINY_RENDERER,
        physicsClientId=client,
    )
    return np.reshape(np.asarray(pixels, dtype=np.uint8), (height, width, 4))[..., :3]


def render_views(client: int, target: np.ndarray, *, width: int = 320, height: int = 240,
                 distance: float = 0.45) -> bytes:
    """PNG of the :data:`VIEWS` of the current scene side by side (width doubled)."""
    if width < 16 or height < 16:
        raise ValueError(f"image must be at least 16x16 pixels per view, got {width}x{height}")
    images = [view(client, target, yaw, pitch, width=width, height=height, distance=distance)
              for yaw, pitch in VIEWS]
    return encode_png(np.concatenate(images, axis=1))
