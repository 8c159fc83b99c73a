"""The inverse of the taxel model: a fingertip patch's readings and pose -> one contact.

Patch frame
-----------
A tactile patch (a XELA uSkin-like 4 x 4 grid of tri-axial taxels) reports, per taxel, the
force the object exerts on the skin in the *patch frame*: its origin is the centre of the taxel
grid on the skin surface, +x runs along the grid's columns, +y along its rows toward the
fingertip's end (row 0 is the row nearest the tip) and +z points into the finger, so a pressing
object reads a positive z (normal) and (x, y) are the shear components. The contact normal that
points from the finger into the object is therefore the patch's -z axis.

Taxel ``(r, c)`` sits at ``(pitch (c - (cols - 1) / 2), pitch ((rows - 1) / 2 - r), 0)`` in
the patch frame. A robot reports each patch's frame in the world frame from its forward
kinematics; nothing else about the hand is needed to rebuild the contacts.

Reconstruction is the rule the simulated sensor uses, :func:`graspbo.grasp.taxels.patch_force`:
taxels whose normal reading is below the layout's threshold are inactive; a fingertip with active
taxels gives one contact at the normal-force-weighted centroid of their centres, with the summed
normal force, and with the normal opposite to the resultant force of the active taxels (shear and
normal together): for a contact force inside the friction cone this is off the true normal by at
most ``atan(mu)``, while the patch's own -z axis is off by the patch's tilt against the surface,
large when a fingertip's edge touches a curved object. A purely normal load gives the patch's -z
axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from graspbo.grasp.contact import Contact
from graspbo.grasp.taxels import patch_force
from graspbo.transforms import quaternion_to_matrix


@dataclass(frozen=True)
class TaxelLayout:
    """Geometry and contact threshold of one fingertip patch.

    The defaults describe the project's CLASH hand model (the patch the simulator mounts on each
    distal phalanx); a real XELA XR1944 has a pitch of about 4.7 mm.

    Parameters
    ----------
    rows, cols : int
        Taxel grid, default 4 x 4.
    pitch : float
        Distance between neighbouring taxel centres, metres, default 0.006.
    threshold : float
        Smallest normal reading of an active taxel, newtons, default 0.05 (readings are tared:
        zero means no load).

    Raises
    ------
    ValueError
        For a grid smaller than 1 x 1, a non-positive pitch or a negative threshold.
    """

    rows: int = 4
    cols: int = 4
    pitch: float = 0.006
    threshold: float = 0.05

    def __post_init__(self) -> None:
        for name in ("rows", "cols"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 64:
                raise ValueError(f"TaxelLayout.{name} must be an integer in [1, 64], got {value!r}")
        if not (math.isfinite(self.pitch) and self.pitch > 0.0):
            raise ValueError(f"TaxelLayout.pitch must be positive, got {self.pitch}")
        if not (math.isfinite(self.threshold) and self.threshold >= 0.0):
            raise ValueError(f"TaxelLayout.threshold must be >= 0, got {self.threshold}")

    @property
    def shape(self) -> tuple[int, int, int]:
        """Shape of one patch's readings: ``(rows, cols, 3)``."""
        return (self.rows, self.cols, 3)

    def centers(self) -> np.ndarray:
        """Taxel centres in the patch frame, metres, shape ``(rows, cols, 3)``."""
        x = self.pitch * (np.arange(self.cols) - (self.cols - 1) / 2.0)
        y = self.pitch * ((self.rows - 1) / 2.0 - np.arange(self.rows))
        yy, xx = np.meshgrid(y, x, indexing="ij")
        return np.stack([xx, yy, np.zeros_like(xx)], axis=-1)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (inverse: :meth:`from_dict`)."""
        return {"rows": self.rows, "cols": self.cols, "pitch": self.pitch,
                "threshold": self.threshold}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TaxelLayout:
        """Rebuild a layout from :meth:`to_dict` output."""
        return cls(rows=int(data["rows"]), cols=int(data["cols"]), pitch=float(data["pitch"]),
                   threshold=float(data["threshold"]))


def quaternion_matrix(quaternion: ArrayLike) -> np.ndarray:
    """Rotation matrix (3, 3) of a quaternion ``(x, y, z, w)``; it is normalized first.

    Raises
    ------
    ValueError
        For a zero or non-finite quaternion.
    """
    q = np.asarray(quaternion, dtype=float).reshape(-1)
    norm = float(np.linalg.norm(q)) if q.shape == (4,) else 0.0
    if not (math.isfinite(norm) and norm > 1e-9):
        raise ValueError(f"orientation must be a non-zero quaternion (x, y, z, w), got {q}")
    return quaternion_to_matrix(q)


def patch_contact(
    taxels: ArrayLike,
    position: ArrayLike,
    orientation: ArrayLike,
    layout: TaxelLayout,
    *,
    finger: int | None = None,
    link: str | None = None,
) -> Contact | None:
    """The contact a fingertip patch reports, world frame, or ``None`` without active taxels.

    Parameters
    ----------
    taxels : array_like, shape (rows, cols, 3)
        Tared readings (x, y shear, z normal), newtons, in the patch frame.
    position : array_like, shape (3,)
        Patch frame origin in the world frame, metres.
    orientation : array_like, shape (4,)
        Patch frame orientation in the world frame, quaternion ``(x, y, z, w)``.
    layout : TaxelLayout
        The patch's geometry and threshold.
    finger, link : int or None, str or None
        Recorded on the contact.

    Raises
    ------
    ValueError
        For readings of another shape than ``layout.shape`` or non-finite input.
    """
    readings = np.asarray(taxels, dtype=float)
    if readings.shape != layout.shape:
        raise ValueError(f"taxels must have shape {layout.shape}, got {readings.shape}")
    if not np.all(np.isfinite(readings)):
        raise ValueError("taxel readings must be finite")
    measured = patch_force(readings, layout.centers(), layout.threshold)
    if measured is None:
        return None
    rotation = quaternion_matrix(orientation)
    origin = np.asarray(position, dtype=float)
    return Contact(
        position=origin + rotation @ measured.centroid,
        normal=-(rotation @ measured.resultant),
        force=measured.force,
        finger=finger,
        link=link,
    )


def point_jacobian(frame_jacobian: ArrayLike, origin: ArrayLike, point: ArrayLike) -> np.ndarray:
    """Position Jacobian of a point fixed to a link, from the link frame's geometric Jacobian.

    The point's velocity is ``v_o + omega x (point - origin)``, so its Jacobian is
    ``J_v - [point - origin]_x J_omega``.

    Parameters
    ----------
    frame_jacobian : array_like, shape (6, n_q)
        Linear rows (velocity of ``origin``) then angular rows, world frame.
    origin : array_like, shape (3,)
        The point the linear rows refer to, world frame.
    point : array_like, shape (3,)
        A point fixed to the same link, world frame.

    Returns
    -------
    ndarray, shape (3, n_q)
    """
    jacobian = np.asarray(frame_jacobian, dtype=float)
    if jacobian.ndim != 2 or jacobian.shape[0] != 6:
        raise ValueError(f"a frame Jacobian has shape (6, n_joints), got {jacobian.shape}")
    r = np.asarray(point, dtype=float) - np.asarray(origin, dtype=float)
    skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    return jacobian[:3] - skew @ jacobian[3:]
