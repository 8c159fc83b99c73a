"""A URDF's kinematic tree, read without a simulator: links, joints, chains and subtrees.

A robot description (:mod:`graspbo.robots.description`) names links and joints of a URDF; this
module checks that they exist and connect, and writes the parts an engine loads as bodies of
their own: the arm's chain from its base to its last moving link, and the hand's subtree from
its root link. A written part refers to the original's meshes by absolute path, so it loads
from anywhere (the original files are never copied or changed).
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.transforms import rpy_matrix, transform

#: Joint types that move.
MOVING = ("revolute", "prismatic", "continuous")


class RobotDescriptionError(ValueError):
    """A robot description or its URDF cannot be used (the message is one line)."""


def _numbers(text: str | None, count: int, what: str) -> np.ndarray:
    if text is None:
        return np.zeros(count)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        raise RobotDescriptionError(f"{what}: {text!r} is not {count} numbers") from None
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise RobotDescriptionError(f"{what}: {text!r} is not {count} finite numbers")
    return values


def origin_transform(element: ET.Element | None, what: str) -> np.ndarray:
    """The (4, 4) transform of an ``<origin xyz rpy>`` element (identity when absent)."""
    if element is None:
        return np.eye(4)
    xyz = _numbers(element.get("xyz"), 3, f"{what} origin xyz")
    rpy = _numbers(element.get("rpy"), 3, f"{what} origin rpy")
    return transform(rpy_matrix(*rpy), xyz)


@dataclass(frozen=True, eq=False)
class UrdfJoint:
    """One joint of a URDF.

    Attributes
    ----------
    name, kind, parent, child : str
        Its name, type (``revolute``, ``prismatic``, ``fixed``...) and the links it joins.
    origin : ndarray, shape (4, 4)
        The child link's frame in the parent link's frame at zero joint position.
    axis : ndarray, shape (3,)
        Unit axis in the child frame (x when the URDF gives none).
    lower, upper, effort : float or None
        Its limits (``None`` where the URDF gives none).
    mimic : tuple of (str, float, float) or None
        The URDF's ``<mimic>``: the joint it follows, its multiplier and offset (``q =
        multiplier q_followed + offset``; 1 and 0 where the tag gives none); ``None``: none.
    """

    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float | None
    upper: float | None
    effort: float | None
    mimic: tuple[str, float, float] | None = None

    @property
    def moving(self) -> bool:
        """Whether the joint moves (revolute, prismatic, continuous)."""
        return self.kind in MOVING


def _mimic(element: ET.Element | None, what: str) -> tuple[str, float, float] | None:
    """A ``<mimic joint= multiplier= offset=>`` tag as (joint, multiplier, offset)."""
    if element is None:
        return None
    followed = element.get("joint")
    if not followed:
        raise RobotDescriptionError(f"{what}: <mimic> names no joint")
    multiplier = _limit(element, "multiplier", what, tag="mimic")
    offset = _limit(element, "offset", what, tag="mimic")
    return (followed, 1.0 if multiplier is None else multiplier,
            0.0 if offset is None else offset)


def _limit(element: ET.Element | None, key: str, what: str, *,
           tag: str = "limit") -> float | None:
    """The number of attribute ``key`` of a ``<limit>`` (or ``tag``) element, if given."""
    if element is None or element.get(key) is None:
        return None
    text = element.get(key)
    try:
        value = float(text or "")
    except ValueError:
        raise RobotDescriptionError(f"{what}: {tag} {key}={text!r} is not a number") from None
    if not np.isfinite(value):
        raise RobotDescriptionError(f"{what}: {tag} {key}={text!r} is not finite")
    return value


class UrdfTree:
    """The links and joints of a URDF file, checked to form one tree.

    Parameters
    ----------
    path : Path
        The URDF file.

    Raises
    ------
    RobotDescriptionError
        The file cannot be read or parsed, a joint names a link the file does not have, a link
        has two parents, or the links do not form one tree.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        try:
            self._root = ET.parse(self.path).getroot()
        except (OSError, ET.ParseError) as error:
            raise RobotDescriptionError(f"cannot read URDF {self.path}: {error}") from None
        self.links: dict[str, ET.Element] = {}
        for link in self._root.findall("link"):
            self.links[link.get("name", "")] = link
        self.joints: dict[str, UrdfJoint] = {}
        self._parent_joint: dict[str, UrdfJoint] = {}
        for element in self._root.findall("joint"):
            joint = self._joint(element)
            if joint.child in self._parent_joint:
                raise RobotDescriptionError(f"{self.path.name}: link {joint.child!r} has two "
                                            "parent joints")
            self.joints[joint.name] = joint
            self._parent_joint[joint.child] = joint
        roots = [name for name in self.links if name not in self._parent_joint]
        if len(roots) != 1:
            raise RobotDescriptionError(f"{self.path.name}: expected one root link, found "
                                        f"{roots}")
        self.root = roots[0]

    def _joint(self, element: ET.Element) -> UrdfJoint:
        name = element.get("name", "")
        what = f"{self.path.name}: joint {name!r}"
        parent, child = element.find("parent"), element.find("child")
        if parent is None or child is None:
            raise RobotDescriptionError(f"{what} lacks a parent or a child link")
        links = (parent.get("link", ""), child.get("link", ""))
        for link in links:
            if link not in self.links:
                raise RobotDescriptionError(f"{what} names link {link!r}, which the file does "
                                            "not have")
        axis_element = element.find("axis")
        axis = (_numbers(axis_element.get("xyz"), 3, f"{what} axis")
                if axis_element is not None else np.array([1.0, 0.0, 0.0]))
        kind = element.get("type", "")
        norm = float(np.linalg.norm(axis))
        if kind in MOVING and norm < 1e-12:
            raise RobotDescriptionError(f"{what} has a zero axis")
        limit = element.find("limit")
        return UrdfJoint(name=name, kind=kind, parent=links[0], child=links[1],
                         origin=origin_transform(element.find("origin"), what),
                         axis=axis / norm if norm > 0 else axis,
                         lower=_limit(limit, "lower", what), upper=_limit(limit, "upper", what),
                         effort=_limit(limit, "effort", what),
                         mimic=_mimic(element.find("mimic"), what))

    # ------------------------------------------------------------------ queries
    def require_link(self, name: str, role: str) -> None:
        """Raise a one-line error when the file has no link ``name`` (named as ``role``)."""
        if name not in self.links:
            raise RobotDescriptionError(f"{role} link {name!r} is not in {self.path.name}")

    def require_joint(self, name: str, role: str) -> UrdfJoint:
        """The joint ``name``, or a one-line error naming ``role``."""
        if name not in self.joints:
            raise RobotDescriptionError(f"{role} joint {name!r} is not in {self.path.name}")
        return self.joints[name]

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link`` (``None`` for the root)."""
        return self._parent_joint.get(link)

    def chain(self, base: str, tip: str) -> list[UrdfJoint]:
        """The joints from link ``base`` down to link ``tip``, in order.

        Raises
        ------
        RobotDescriptionError
            ``tip`` does not hang below ``base``.
        """
        self.require_link(base, "chain base")
        self.require_link(tip, "chain tip")
        joints: list[UrdfJoint] = []
        link = tip
        while link != base:
            joint = self._parent_joint.get(link)
            if joint is None:
                raise RobotDescriptionError(f"{self.path.name}: link {tip!r} does not hang "
                                            f"below link {base!r}: not a connected chain")
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def chain_transform(self, base: str, tip: str) -> np.ndarray:
        """The frame of ``tip`` in the frame of ``base`` with every joint between them at zero,
        (4, 4)."""
        frame = np.eye(4)
        for joint in self.chain(base, tip):
            frame = frame @ joint.origin
        return frame

    def subtree(self, root: str) -> list[str]:
        """The links at and below ``root``, depth first in the file's joint order."""
        self.require_link(root, "subtree root")
        children: dict[str, list[str]] = {}
        for joint in self.joints.values():
            children.setdefault(joint.parent, []).append(joint.child)
        order, stack = [], [root]
        while stack:
            link = stack.pop()
            order.append(link)
            stack.extend(reversed(children.get(link, [])))
        return order

    def moving_joints(self, links: list[str]) -> list[UrdfJoint]:
        """The moving joints whose child is among ``links``, in the order of ``links``."""
        joints = [self._parent_joint.get(link) for link in links]
        return [joint for joint in joints if joint is not None and joint.moving]

    def moved_mass(self, joint: UrdfJoint) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass, centre of mass and inertia about that centre (child frame, joint at zero) of
        everything a joint moves: its child's subtree, from the ``<inertial>`` elements."""
        return self.mass_properties([(link, self.chain_transform(joint.child, link))
                                     for link in self.subtree(joint.child)])

    def mass_properties(self, members: list[tuple[str, np.ndarray]], *,
                        min_mass: float | None = None) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass, centre of mass and inertia about that centre of rigidly joined links, from
        their ``<inertial>`` elements, in a frame of the caller's.

        Parameters
        ----------
        members : list of (str, ndarray)
            Each link and its frame (4, 4) in the frame the result is wanted in.
        min_mass : float or None
            Links of at most this mass are left out (their inertia too); ``None`` keeps every
            link with an ``<inertial>``.

        Returns
        -------
        mass, centre, inertia : float, ndarray (3,), ndarray (3, 3)
            ``(0, 0, 0)`` when no link counts.
        """
        total, weighted = 0.0, np.zeros(3)
        parts: list[tuple[float, np.ndarray, np.ndarray]] = []
        for link, in_frame in members:
            inertial = self.links[link].find("inertial")
            if inertial is None:
                continue
            mass_element = inertial.find("mass")
            mass = _limit(mass_element, "value", f"link {link!r} mass") or 0.0
            if min_mass is not None and mass <= min_mass:
                continue
            frame = in_frame @ origin_transform(inertial.find("origin"),
                                                f"link {link!r} inertial")
            inertia_element = inertial.find("inertia")
            values = {key: (_limit(inertia_element, key, f"link {link!r} inertia") or 0.0)
                      for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            local = np.array([[values["ixx"], values["ixy"], values["ixz"]],
                              [values["ixy"], values["iyy"], values["iyz"]],
                              [values["ixz"], values["iyz"], values["izz"]]])
            rotation = frame[:3, :3]
            parts.append((mass, frame[:3, 3], rotation @ local @ rotation.T))
            total += mass
            weighted += mass * frame[:3, 3]
        centre = weighted / total if total > 0 else np.zeros(3)
        inertia = np.zeros((3, 3))
        for mass, position, local in parts:
            offset = position - centre
            inertia += local + mass * (offset @ offset * np.eye(3) - np.outer(offset, offset))
        return total, centre, inertia

    # ------------------------------------------------------------------ parts as URDF
    def part_urdf(self, links: list[str], name: str) -> str:
        """URDF text of the links ``links`` (the first its root) and the joints among them,
        their meshes referred to by absolute path."""
        keep = set(links)
        robot = ET.Element("robot", {"name": name})
        for link in links:
            element = copy.deepcopy(self.links[link])
            for mesh in element.iter("mesh"):
                mesh.set("filename", self._absolute(mesh.get("filename", "")))
            robot.append(element)
        for element in self._root.findall("joint"):
            parent, child = element.find("parent"), element.find("child")
            if (parent is not None and child is not None and parent.get("link") in keep
                    and child.get("link") in keep and child.get("link") != links[0]):
                robot.append(copy.deepcopy(element))
        for material in self._root.findall("material"):
            robot.insert(0, copy.deepcopy(material))
        return ET.tostring(robot, encoding="unicode")

    def _absolute(self, filename: str) -> str:
        """A mesh's absolute path: relative ones (and ``package://`` ones, as PyBullet reads
        them) from the URDF's directory."""
        path = Path(filename.removeprefix("package://").removeprefix("file://"))
        resolved = path if path.is_absolute() else (self.path.parent / path).resolve()
        if not resolved.is_file():
            raise RobotDescriptionError(f"{self.path.name}: mesh {filename!r} not found "
                                        f"({resolved})")
        return str(resolved)


__all__ = ["MOVING", "RobotDescriptionError", "UrdfJoint", "UrdfTree", "origin_transform"]
