"""Forward kinematics of a serial arm in NumPy, vectorised over many joint vectors.

The chain is read from the arm's URDF (joint origins, axes and limits), so the same model that
PyBullet loads is the one sampled here. Batch forward kinematics is what makes a capability map
cheap to build: millions of joint vectors map to flange poses without a simulator call.

Shapes: ``q`` is ``(n, dof)``; poses are homogeneous transforms ``(n, 4, 4)``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.transforms import axis_angle, rpy_matrix, transform


class KinematicsError(ValueError):
    """The URDF does not describe a serial chain of revolute joints that can be used."""


def _child(element: ET.Element, tag: str, path: str | Path) -> ET.Element:
    """The ``tag`` child of a URDF element, which the chain needs."""
    child = element.find(tag)
    if child is None:
        raise KinematicsError(f"{path}: joint {element.get('name')!r} has no <{tag}>")
    return child


def _attribute(element: ET.Element, name: str, path: str | Path) -> str:
    """The ``name`` attribute of a URDF element, which the chain needs."""
    value = element.get(name)
    if value is None:
        raise KinematicsError(f"{path}: <{element.tag}> has no {name!r} attribute")
    return value


@dataclass(frozen=True, eq=False)
class SerialChain:
    """A chain of revolute joints from the robot's base link to its last (flange) link.

    Parameters
    ----------
    joint_names : tuple of str
        Movable joints from base to tip.
    origins : ndarray, shape (dof, 4, 4)
        Fixed transform from each joint's parent link frame to the joint frame at ``q = 0``.
    axes : ndarray, shape (dof, 3)
        Unit rotation axis of each joint in its own frame.
    lower, upper : ndarray, shape (dof,)
        Joint limits, radians.
    """

    joint_names: tuple[str, ...]
    origins: np.ndarray
    axes: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def dof(self) -> int:
        """Number of movable joints."""
        return len(self.joint_names)

    @classmethod
    def from_urdf(cls, path: str | Path) -> SerialChain:
        """Read the revolute chain of a URDF whose joints form a single path.

        Raises
        ------
        KinematicsError
            If the file has no revolute joints, a branch, or a joint without limits.
        """
        root = ET.parse(path).getroot()
        joints: dict[str, ET.Element] = {}
        for joint in root.findall("joint"):
            parent = _attribute(_child(joint, "parent", path), "link", path)
            if parent in joints:
                raise KinematicsError(f"{path}: link {parent!r} has several child joints")
            joints[parent] = joint
        children = {_attribute(_child(j, "child", path), "link", path) for j in joints.values()}
        roots = [link for link in joints if link not in children]
        if len(roots) != 1:
            raise KinematicsError(f"{path}: expected one root link, found {roots}")
        names: list[str] = []
        origins: list[np.ndarray] = []
        axes: list[np.ndarray] = []
        lower: list[float] = []
        upper: list[float] = []
        pending = np.eye(4)
        link = roots[0]
        while link in joints:
            joint = joints[link]
            origin = joint.find("origin")
            xyz = np.fromstring(origin.get("xyz", "0 0 0"), sep=" ") if origin is not None else 0
            rpy = np.fromstring(origin.get("rpy", "0 0 0"), sep=" ") if origin is not None else 0
            fixed = transform(rpy_matrix(*np.broadcast_to(rpy, 3)), np.broadcast_to(xyz, 3))
            kind = joint.get("type")
            if kind == "fixed":
                pending = pending @ fixed
            elif kind == "revolute":
                limit = joint.find("limit")
                low = limit.get("lower") if limit is not None else None
                high = limit.get("upper") if limit is not None else None
                if low is None or high is None:
                    raise KinematicsError(f"{path}: joint {joint.get('name')!r} has no limits")
                axis_node = joint.find("axis")
                axis = (
                    np.fromstring(_attribute(axis_node, "xyz", path), sep=" ")
                    if axis_node is not None else np.array([1.0, 0.0, 0.0])
                )
                names.append(_attribute(joint, "name", path))
                origins.append(pending @ fixed)
                axes.append(axis / np.linalg.norm(axis))
                lower.append(float(low))
                upper.append(float(high))
                pending = np.eye(4)
            else:
                raise KinematicsError(f"{path}: joint type {kind!r} is not supported")
            link = _attribute(_child(joint, "child", path), "link", path)
        if not names:
            raise KinematicsError(f"{path}: no revolute joints")
        if not np.allclose(pending, np.eye(4)):
            raise KinematicsError(f"{path}: fixed joints after the last revolute joint")
        return cls(tuple(names), np.array(origins), np.array(axes), np.array(lower),
                   np.array(upper))

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Flange (last link) frames in the base-link frame.

        Parameters
        ----------
        q : ndarray, shape (n, dof) or (dof,)

        Returns
        -------
        ndarray, shape (n, 4, 4) or (4, 4)
        """
        q = np.asarray(q, dtype=float)
        single = q.ndim == 1
        q = np.atleast_2d(q)
        if q.shape[1] != self.dof:
            raise ValueError(f"q must have {self.dof} columns, got shape {q.shape}")
        n = len(q)
        rotation = np.broadcast_to(self.origins[0][:3, :3], (n, 3, 3)).copy()
        position = np.broadcast_to(self.origins[0][:3, 3], (n, 3)).copy()
        for index in range(self.dof):
            if index > 0:
                origin = self.origins[index]
                position = position + rotation @ origin[:3, 3]
                rotation = rotation @ origin[:3, :3]
            axis = self.axes[index]
            if np.allclose(np.abs(axis), [0.0, 0.0, 1.0]):
                # Rotation about +/-z only mixes the first two columns: cheaper than a matmul.
                angle = q[:, index] * axis[2]
                c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
                x_col, y_col = rotation[:, :, 0].copy(), rotation[:, :, 1].copy()
                rotation[:, :, 0] = c * x_col + s * y_col
                rotation[:, :, 1] = c * y_col - s * x_col
            else:
                rotation = rotation @ axis_angle(axis, q[:, index])
        frames = np.zeros((n, 4, 4))
        frames[:, :3, :3] = rotation
        frames[:, :3, 3] = position
        frames[:, 3, 3] = 1.0
        return frames[0] if single else frames

