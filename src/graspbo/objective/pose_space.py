"""The paper's grasp parameterization: palm position and roll, the palm aimed at the object centre.

Decoding a point ``(x, y, z, roll)`` (optionally ``stiffness``) into a :class:`GraspPose`:

- The palm frame's origin (the centre of the palm's inner face, see :mod:`graspbo.sim.hand.spec`) is
  put at ``(x, y, z)``, world frame. The search box is the object's axis-aligned bounding box
  enlarged by the finger length in every direction, but never below ``floor`` (the support
  plane the object rests on plus a clearance): a palm under the table top can only score 0.
- The palm normal, palm frame +z, points from that position to the aim point ``center``: unit
  approach direction ``a = (center - p) / |center - p|``. With ``d = center - p`` the *pitch*
  ``theta = atan2(hypot(d_x, d_y), d_z)`` in ``[0, pi]`` is the angle between ``a`` and world +z
  and the *yaw* ``phi = atan2(d_y, d_x)`` is its azimuth.
- The palm orientation is ``R = Rz(phi) Ry(theta) Rz(roll)`` (rotations about the world z, then
  the rotated y, then the palm normal itself): ``Rz(phi) Ry(theta)`` takes +z onto ``a`` and
  ``roll`` turns the hand about ``a``.
- Zero-roll reference: at ``roll = 0`` the palm +y axis is horizontal, ``y0 = (e_z x a) /
  |e_z x a|``, and palm +x is ``x0 = y0 x a``, the direction in the vertical plane through ``a``
  that points downward for a sideways approach (the thumb is then above the two fingers). A
  positive roll turns +x toward +y (right hand about ``a``). ``roll`` and ``roll + 2 pi`` give the
  same pose; the box includes ``roll = pi``, decoded as ``-pi``.
- Degenerate positions, deterministic: directly above or below the aim point (``d_x = d_y = 0``)
  the yaw is 0, so zero roll has palm +y = world +y (palm +x = world -x from above, +x from below).
  A position within :data:`AIM_TOLERANCE` of the aim point has no direction to it: the hand then
  approaches straight down (pitch ``pi``, yaw 0), as from directly above.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import FloatArray
from graspbo.bo.space import Space
from graspbo.outcome import GraspPose
from graspbo.transforms import (
    axis_angle_quaternion,
    canonical_quaternion,
    quaternion_multiply,
    wrap_angle,
)

SpaceKind = Literal["pose", "pose+stiffness"]
SPACE_KINDS: tuple[SpaceKind, ...] = ("pose", "pose+stiffness")

#: Names of the optimized parameters, in order; ``stiffness`` is appended for "pose+stiffness".
POSE_PARAMETERS = ("x", "y", "z", "roll")

#: Distance (metres) under which the palm counts as sitting on the aim point: far below any
#: physical offset (a micrometre is 1e-6) and far above round-off of coordinates of order 1 m.
AIM_TOLERANCE = 1e-9

_Z_AXIS = np.array([0.0, 0.0, 1.0])
_Y_AXIS = np.array([0.0, 1.0, 0.0])


def aim_angles(positions: ArrayLike, center: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Pitch and yaw that aim palm +z from ``positions`` at ``center``.

    Parameters
    ----------
    positions : array_like, shape (..., 3)
        Palm positions, world frame, metres.
    center : array_like, shape (3,)
        Aim point, world frame, metres.

    Returns
    -------
    pitch : ndarray, shape (...)
        Angle between the approach direction and world +z, in ``[0, pi]``.
    yaw : ndarray, shape (...)
        Azimuth of the approach direction, in ``(-pi, pi]``; 0 in the degenerate cases of the
        module docstring.
    """
    d = np.asarray(center, dtype=float) - np.asarray(positions, dtype=float)
    horizontal = np.hypot(d[..., 0], d[..., 1])
    at_center = np.linalg.norm(d, axis=-1) <= AIM_TOLERANCE
    pitch = np.where(at_center, math.pi, np.arctan2(horizontal, d[..., 2]))
    yaw = np.where(at_center | (horizontal == 0.0), 0.0, np.arctan2(d[..., 1], d[..., 0]))
    return pitch, yaw


def aim_orientation(positions: ArrayLike, center: ArrayLike, roll: ArrayLike) -> FloatArray:
    """Palm orientations ``Rz(yaw) Ry(pitch) Rz(roll)`` aimed at ``center``.

    Parameters
    ----------
    positions : array_like, shape (..., 3)
        Palm positions, world frame, metres.
    center : array_like, shape (3,)
        Aim point, world frame, metres.
    roll : array_like, shape (...)
        Rotation about the palm normal, radians, from the zero-roll reference of the module.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions ``(x, y, z, w)`` with ``w >= 0``.
    """
    pitch, yaw = aim_angles(positions, center)
    roll = np.asarray(roll, dtype=float)
    q = quaternion_multiply(
        axis_angle_quaternion(_Z_AXIS, yaw),
        quaternion_multiply(
            axis_angle_quaternion(_Y_AXIS, pitch), axis_angle_quaternion(_Z_AXIS, roll)
        ),
    )
    return canonical_quaternion(q)


def _vector3(value: ArrayLike, name: str) -> FloatArray:
    array = np.array(value, dtype=float).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be a finite 3-vector, got {value!r}")
    array.setflags(write=False)
    return array


class PoseSpace:
    """The optimized grasp parameters of one object and their decoding into palm poses.

    Parameters
    ----------
    bounds_lower, bounds_upper : array_like, shape (3,)
        The object's axis-aligned bounding box, world frame, metres.
    center : array_like, shape (3,)
        The aim point of the palm normal (the object centre), world frame; it must lie inside
        the search box.
    finger_length : float
        Finger length (proximal + distal phalanx), metres: the box enlargement on every side.
    stiffness_range : (float, float) or None
        Bounds of the finger stiffness, N·m/rad, ``0 < low < high``, making ``stiffness`` a
        fifth parameter (space ``"pose+stiffness"``); ``None`` (default) is the paper's 4-D pose.
    floor : float or None
        Lowest palm height of the search box, metres (e.g. the table top plus a clearance); it
        is lowered to the aim point's height if that is lower. ``None``: no floor (the paper's
        box).

    Attributes
    ----------
    space : graspbo.bo.Space
        Box of ``x, y, z`` (metres, the enlarged bounding box), ``roll`` (``[-pi, pi]``,
        radians) and optionally ``stiffness``.

    Raises
    ------
    ValueError
        For non-finite or inverted bounds, a non-positive finger length, a centre outside the
        search box or an invalid stiffness range.
    """

    def __init__(
        self,
        bounds_lower: ArrayLike,
        bounds_upper: ArrayLike,
        center: ArrayLike,
        *,
        finger_length: float,
        stiffness_range: tuple[float, float] | None = None,
        floor: float | None = None,
    ):
        lower = _vector3(bounds_lower, "bounds_lower")
        upper = _vector3(bounds_upper, "bounds_upper")
        if np.any(lower > upper):
            raise ValueError(f"bounds_lower {lower.tolist()} exceeds bounds_upper {upper.tolist()}")
        finger_length = float(finger_length)
        if not (math.isfinite(finger_length) and finger_length > 0.0):
            raise ValueError(f"finger_length must be finite and positive, got {finger_length}")
        center = _vector3(center, "center")
        box_lower, box_upper = lower - finger_length, upper + finger_length
        if floor is not None:
            floor = float(floor)
            if not math.isfinite(floor):
                raise ValueError(f"floor must be finite, got {floor}")
            floor = min(floor, float(center[2]))
            box_lower[2] = max(box_lower[2], floor)
        if np.any(center < box_lower) or np.any(center > box_upper):
            raise ValueError(
                f"center {center.tolist()} lies outside the search box "
                f"{box_lower.tolist()} .. {box_upper.tolist()}"
            )
        names = list(POSE_PARAMETERS)
        low = [*box_lower, -math.pi]
        high = [*box_upper, math.pi]
        if stiffness_range is not None:
            values = tuple(float(v) for v in stiffness_range)
            stiff_low, stiff_high = values if len(values) == 2 else (math.nan, math.nan)
            if not (math.isfinite(stiff_high) and 0.0 < stiff_low < stiff_high):
                raise ValueError(
                    f"stiffness_range must be (low, high) with 0 < low < high, got "
                    f"{stiffness_range!r}"
                )
            stiffness_range = (stiff_low, stiff_high)
            names.append("stiffness")
            low.append(stiff_low)
            high.append(stiff_high)
        self.bounds_lower = lower
        self.bounds_upper = upper
        self.center = center
        self.finger_length = finger_length
        self.stiffness_range = stiffness_range
        self.floor = floor
        self.space = Space.box(low, high, names)

    @property
    def periodic(self) -> tuple[int, ...]:
        """Indices of the parameters that are angles over a full turn (the roll: ``-pi`` and
        ``pi`` are the same pose), for an optimizer that treats them as circles."""
        return (POSE_PARAMETERS.index("roll"),)

    @property
    def kind(self) -> SpaceKind:
        """``"pose"`` or ``"pose+stiffness"``."""
        return "pose" if self.stiffness_range is None else "pose+stiffness"

    def decode(self, x: ArrayLike) -> GraspPose:
        """The palm pose of the point ``x`` (shape ``(dim,)``), world frame.

        Raises
        ------
        ValueError
            If ``x`` is not a single finite point of :attr:`space`.
        """
        point = self.space.validate(x)
        if point.ndim != 1:
            raise ValueError(f"decode takes one point ({self.space.dim},), got {point.shape}")
        return self._poses(point[np.newaxis])[0]

    def decode_many(self, points: ArrayLike) -> list[GraspPose]:
        """The palm poses of the points ``(n, dim)``, as :meth:`decode` gives each one, with
        the aiming computed for all of them at once.

        Raises
        ------
        ValueError
            If ``points`` is not a finite stack ``(n, dim)`` of points of :attr:`space`.
        """
        stack = self.space.validate(points)
        if stack.ndim != 2:
            raise ValueError(
                f"decode_many takes a stack (n, {self.space.dim}), got {stack.shape}"
            )
        return self._poses(stack)

    def _poses(self, stack: FloatArray) -> list[GraspPose]:
        """The poses of a validated stack ``(n, dim)``."""
        orientations = aim_orientation(stack[:, :3], self.center, wrap_angle(stack[:, 3]))
        optimized_stiffness = self.stiffness_range is not None
        names = self.space.names
        return [
            GraspPose(
                position=point[:3],
                orientation=orientation,
                stiffness=float(point[4]) if optimized_stiffness else None,
                params={name: float(v) for name, v in zip(names, point, strict=True)},
            )
            for point, orientation in zip(stack, orientations, strict=True)
        ]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (inverse: :meth:`from_dict`), e.g. for a run's config."""
        return {
            "kind": self.kind,
            "bounds_lower": self.bounds_lower.tolist(),
            "bounds_upper": self.bounds_upper.tolist(),
            "center": self.center.tolist(),
            "finger_length": self.finger_length,
            "stiffness_range": None if self.stiffness_range is None else list(self.stiffness_range),
            "floor": self.floor,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PoseSpace:
        """Rebuild a pose space from :meth:`to_dict` output."""
        stiffness = data.get("stiffness_range")
        return cls(
            data["bounds_lower"],
            data["bounds_upper"],
            data["center"],
            finger_length=data["finger_length"],
            stiffness_range=None if stiffness is None else tuple(stiffness),
            floor=data.get("floor"),
        )

    def __repr__(self) -> str:
        return (
            f"PoseSpace(kind={self.kind!r}, bounds_lower={self.bounds_lower.tolist()}, "
            f"bounds_upper={self.bounds_upper.tolist()}, center={self.center.tolist()}, "
            f"finger_length={self.finger_length}, floor={self.floor})"
        )
