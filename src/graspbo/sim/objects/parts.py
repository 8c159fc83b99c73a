"""The object's convex parts, read from the URDF PyBullet loads: one decomposition for both engines.

:func:`graspbo.sim.objects.catalogue.load_object` resolves every object to a URDF whose
collision meshes are already the cached V-HACD compounds (one convex hull per OBJ group,
:func:`graspbo.sim.objects.meshes.vhacd_compound`); PyBullet loads each group as one hull of a
compound. Here the same file is read into the same parts: every group of an OBJ collision mesh
is one convex part (MuJoCo collides a mesh as its convex hull), and boxes, cylinders and
spheres stay primitives. Nothing is decomposed again. MuJoCo builds its object from them; both
engines place an object at a rest pose by them (:func:`rest_placement`), and the PyBullet scene
finds the bottom of a turned compound of primitives from them.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.sim.objects import ObjectNotFoundError
from graspbo.sim.objects.catalogue import ObjectModel
from graspbo.sim.objects.meshes import stl_to_obj
from graspbo.transforms import quaternion_to_matrix, rpy_matrix

#: PyBullet's friction coefficient of a link whose URDF names none.
DEFAULT_FRICTION = 0.5
#: Points per circle edge of a cylinder's surface sample (its bounds and radius).
CIRCLE_POINTS = 64


@dataclass(frozen=True, eq=False)
class ConvexPart:
    """One convex piece of an object, in the object's link frame.

    Parameters
    ----------
    kind : {"box", "cylinder", "sphere", "mesh"}
        MuJoCo geom type.
    size : tuple of float
        MuJoCo's size of the primitive (box half-sizes; cylinder radius and half-length;
        sphere radius); empty for a mesh.
    position : ndarray, shape (3,)
        Part frame origin, metres.
    rotation : ndarray, shape (3, 3)
        Part frame orientation.
    vertices : ndarray, shape (n, 3)
        A mesh part's vertices in its own frame, metres (its convex hull is the part).
    """

    kind: str
    size: tuple[float, ...]
    position: np.ndarray
    rotation: np.ndarray
    vertices: np.ndarray

    def surface_points(self) -> np.ndarray:
        """Points of the part's surface in the link frame, shape (m, 3): every vertex of a
        mesh or box, the rims of a cylinder, the axis points of a sphere (enough for its
        axis-aligned bounds in any orientation to within a few per cent of its radius)."""
        if self.kind == "mesh":
            local = self.vertices
        elif self.kind == "box":
            hx, hy, hz = self.size
            local = np.array([[x, y, z] for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)])
        elif self.kind == "cylinder":
            radius, half = self.size
            angles = np.linspace(0.0, 2.0 * math.pi, CIRCLE_POINTS, endpoint=False)
            ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
            local = np.vstack([np.column_stack([ring, np.full(len(ring), z)])
                               for z in (-half, half)])
        else:
            radius = self.size[0]
            directions = np.vstack([np.eye(3), -np.eye(3), np.array(
                [[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) / math.sqrt(3)])
            local = radius * directions
        return np.asarray(local, dtype=float) @ self.rotation.T + self.position


@dataclass(frozen=True, eq=False)
class ObjectParts:
    """An object as MuJoCo builds it: its convex parts, mass and friction.

    Parameters
    ----------
    label : str
        The object's display name.
    parts : tuple of ConvexPart
        The collision geometry, link frame.
    mass : float
        Mass, kg (the URDF's; the inertia comes from the parts' volume).
    center : ndarray, shape (3,)
        Centre of mass in the link frame, metres: the URDF's inertial origin, which PyBullet
        takes as the centre of mass too.
    friction : float
        Lateral friction coefficient (the URDF's ``<contact>``, else PyBullet's default).
    inertial_rotation : ndarray, shape (3, 3)
        Orientation of the URDF's inertial frame in the link frame (its ``rpy``; identity
        when none is given). PyBullet places a body by this frame (its base frame), so the
        MuJoCo scene turns the link by its inverse to place the object as PyBullet does.
    """

    label: str
    parts: tuple[ConvexPart, ...]
    mass: float
    center: np.ndarray
    friction: float
    inertial_rotation: np.ndarray

    def surface_points(self) -> np.ndarray:
        """Every part's :meth:`ConvexPart.surface_points`, link frame, shape (m, 3)."""
        return np.vstack([part.surface_points() for part in self.parts])


def rest_placement(parts: ObjectParts, rest: Sequence[float],
                   table_top: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the object's link frame goes to start from the rest pose ``rest`` (a
    :data:`graspbo.world.spec.RestPose`: its base frame, the URDF's inertial frame, at x, y, z
    with quaternion x, y, z, w): its position and rotation matrix, the base frame turned to the
    rest's orientation above the rest's (x, y) and the parts' lowest point on ``table_top``.

    The same for both engines (PyBullet places the base frame, MuJoCo the link frame), so an
    object rested in one engine starts in the other in the same pose, whatever the engines'
    contact margins.
    """
    base_rotation = quaternion_to_matrix(np.asarray(rest[3:], dtype=float))
    rotation = base_rotation @ parts.inertial_rotation.T
    position = np.array([rest[0], rest[1], 0.0]) - rotation @ parts.center
    low = (parts.surface_points() @ rotation.T)[:, 2].min()
    position[2] = table_top - low
    return position, rotation


def obj_groups(text: str) -> list[np.ndarray]:
    """The vertices used by each ``o``/``g`` group of an OBJ text's faces (a file with no
    group is one group), metres as written."""
    vertices: list[list[float]] = []
    groups: list[list[int]] = [[]]
    for line in text.splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            vertices.append([float(word) for word in words[1:4]])
        elif words[:1] in (["o"], ["g"]):
            if groups[-1]:
                groups.append([])
        elif words[:1] == ["f"]:
            for corner in words[1:]:
                index = int(corner.split("/")[0])
                groups[-1].append(index - 1 if index > 0 else len(vertices) + index)
    table = np.array(vertices, dtype=float).reshape(-1, 3)
    return [table[sorted(set(group))] for group in groups if len(set(group)) >= 4]


def _floats(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    return default if text is None else tuple(float(word) for word in text.split())


def _mesh_parts(path: Path, scale: np.ndarray, position: np.ndarray,
                rotation: np.ndarray) -> list[ConvexPart]:
    if not path.is_file():
        raise ObjectNotFoundError(f"collision mesh {path} does not exist")
    text = stl_to_obj(path) if path.suffix.lower() == ".stl" else path.read_text(errors="replace")
    groups = obj_groups(text)
    if not groups:
        raise ObjectNotFoundError(f"collision mesh {path} has no part with a volume")
    return [ConvexPart("mesh", (), position, rotation, vertices * scale) for vertices in groups]


def _collision_parts(collision: ElementTree.Element, scale: float,
                     base: Path) -> list[ConvexPart]:
    """The parts of one ``<collision>`` (mesh paths relative to ``base``), scaled."""
    origin = collision.find("origin")
    xyz = np.array(_floats(None if origin is None else origin.get("xyz"), (0.0, 0.0, 0.0)))
    rpy = _floats(None if origin is None else origin.get("rpy"), (0.0, 0.0, 0.0))
    position, rotation = scale * xyz, rpy_matrix(*rpy)
    geometry = collision.find("geometry")
    shape = None if geometry is None else next(iter(geometry), None)
    if shape is None:
        return []
    empty = np.zeros((0, 3))
    if shape.tag == "box":
        half = tuple(scale * v / 2.0 for v in _floats(shape.get("size"), (0.0, 0.0, 0.0)))
        return [ConvexPart("box", half, position, rotation, empty)]
    if shape.tag == "cylinder":
        radius, length = float(shape.get("radius", 0)), float(shape.get("length", 0))
        return [ConvexPart("cylinder", (scale * radius, scale * length / 2.0), position,
                           rotation, empty)]
    if shape.tag == "sphere":
        return [ConvexPart("sphere", (scale * float(shape.get("radius", 0)),), position,
                           rotation, empty)]
    if shape.tag == "mesh":
        mesh_scale = scale * np.array(_floats(shape.get("scale"), (1.0, 1.0, 1.0)))
        return _mesh_parts(base / shape.get("filename", ""), mesh_scale, position, rotation)
    raise ObjectNotFoundError(f"collision geometry <{shape.tag}> is not supported in MuJoCo")


def object_parts(model: ObjectModel) -> ObjectParts:
    """The convex parts, mass and friction of the first link of ``model``'s URDF.

    Raises
    ------
    ObjectNotFoundError
        The URDF cannot be read, or its link has no collision geometry.
    """
    try:
        root = ElementTree.parse(model.urdf).getroot()
    except (ElementTree.ParseError, OSError) as error:
        raise ObjectNotFoundError(f"{model.urdf} is not a readable URDF ({error})") from None
    link = root.find("link")
    if link is None:
        raise ObjectNotFoundError(f"{model.urdf} has no link")
    parts = [part for collision in link.iter("collision")
             for part in _collision_parts(collision, model.scale, Path(model.urdf).parent)]
    if not parts:
        raise ObjectNotFoundError(f"{model.label!r} has no collision geometry")
    origin = link.find("inertial/origin")
    center = model.scale * np.array(_floats(None if origin is None else origin.get("xyz"),
                                            (0.0, 0.0, 0.0)))
    inertial_rotation = rpy_matrix(*_floats(None if origin is None else origin.get("rpy"),
                                            (0.0, 0.0, 0.0)))
    mass_element = link.find("inertial/mass")
    mass = 1.0 if mass_element is None else float(mass_element.get("value", 1.0))
    friction_element = link.find("contact/lateral_friction")
    friction = (DEFAULT_FRICTION if friction_element is None
                else float(friction_element.get("value", DEFAULT_FRICTION)))
    return ObjectParts(model.label, tuple(parts), mass, center, friction, inertial_rotation)


__all__ = ["ConvexPart", "ObjectParts", "obj_groups", "object_parts", "rest_placement"]
