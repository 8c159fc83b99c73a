"""URDFs of objects, written to the cache: prepared copies of URDF files, URDFs of bare meshes
and the built-in approximations of the YCB objects (primitive shapes with YCB dimensions)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from graspbo.cache import cache_dir
from graspbo.files import atomic_write
from graspbo.sim import urdf
from graspbo.sim.objects import ObjectNotFoundError
from graspbo.sim.objects.meshes import digest, obj_group_count, vhacd_compound

#: Friction coefficient given to a bare mesh file (cardboard/plastic against rubber).
DEFAULT_MESH_FRICTION = 0.5
#: Inertia written for bare meshes and approximations, kg m^2 (PyBullet recomputes none).
_INERTIA = (1e-3, 1e-3, 1e-3)
#: Significant digits of the approximations' shapes.
_DIGITS = 5


def _cached(name: str, text: str, *key: bytes) -> Path:
    """``text`` as ``<cache>/urdf/<name>_<digest>.urdf`` (written once); return the path."""
    target = cache_dir() / "urdf" / f"{name}_{digest(*key, text.encode())}.urdf"
    if not target.is_file():
        atomic_write(target, text)
    return target


def _base_link(elements: list[str]) -> str:
    return urdf.link("base_link", [urdf.contact(DEFAULT_MESH_FRICTION), *elements])


def _resolve(filename: str, base: Path) -> Path:
    if filename.startswith("package://"):
        raise ObjectNotFoundError(f"package:// mesh paths are not supported ({filename})")
    path = Path(filename)
    return path if path.is_absolute() else (base / path).resolve()


def prepare_urdf(source: Path) -> Path:
    """A loadable copy of a URDF in the cache: absolute mesh paths, compound collisions.

    Missing visual meshes are replaced by the link's collision mesh (PyBullet refuses a URDF
    whose visual mesh is missing); an STL collision mesh is replaced by its V-HACD compound,
    computed from the link's visual OBJ when present (finer than the STL hull).
    """
    source = source.resolve()
    base = source.parent
    try:
        tree = ElementTree.parse(source)
    except ElementTree.ParseError as error:
        raise ObjectNotFoundError(f"{source} is not readable XML ({error})") from None
    root = tree.getroot()
    if root.tag != "robot" or root.find("link") is None:
        raise ObjectNotFoundError(f"{source} is not a URDF with a link (its root element is "
                                  f"<{root.tag}> with {len(root.findall('link'))} links)")
    for link in root.iter("link"):
        collision_meshes = [m for c in link.iter("collision") for m in c.iter("mesh")]
        visual_meshes = [m for v in link.iter("visual") for m in v.iter("mesh")]
        visual_obj = next(
            (_resolve(m.get("filename", ""), base) for m in visual_meshes
             if m.get("filename", "").lower().endswith(".obj")
             and _resolve(m.get("filename", ""), base).is_file()),
            None,
        )
        for mesh in collision_meshes:
            path = _resolve(mesh.get("filename", ""), base)
            if not path.is_file():
                raise ObjectNotFoundError(f"collision mesh {path} of {source} does not exist")
            if path.suffix.lower() == ".stl":
                path = vhacd_compound(visual_obj if visual_obj is not None else path)
            mesh.set("filename", str(path))
        fallback = collision_meshes[0].get("filename") if collision_meshes else None
        for mesh in visual_meshes:
            path = _resolve(mesh.get("filename", ""), base)
            if path.is_file():
                mesh.set("filename", str(path))
            elif fallback is not None:
                mesh.set("filename", fallback)
            else:
                raise ObjectNotFoundError(f"visual mesh {path} of {source} does not exist")
    text = ElementTree.tostring(root, encoding="unicode")
    return _cached(source.stem, text, str(source).encode())


def mesh_urdf(mesh: Path, mass: float) -> Path:
    """A cached URDF of a bare ``.obj``/``.stl`` mesh of ``mass`` kg.

    An OBJ with several groups is taken as already decomposed; other meshes get a V-HACD
    compound as their collision geometry.
    """
    mesh = mesh.resolve()
    if mesh.suffix.lower() == ".obj" and obj_group_count(mesh) > 1:
        collision = mesh
    else:
        collision = vhacd_compound(mesh)
    visual = mesh if mesh.suffix.lower() == ".obj" else collision
    link = _base_link([urdf.inertial(mass, _INERTIA), urdf.visual(urdf.mesh(visual)),
                       urdf.collision(urdf.mesh(collision))])
    return _cached(mesh.stem, urdf.robot(mesh.stem, [link]))


def _box(size: tuple[float, float, float], xyz: tuple[float, float, float],
         yaw: float | None = None) -> str:
    rpy = None if yaw is None else (0.0, 0.0, yaw)
    return (urdf.origin(xyz, rpy, digits=_DIGITS, angle_digits=_DIGITS)
            + urdf.box(size, digits=_DIGITS))


def _cylinder(radius: float, length: float, xyz: tuple[float, float, float]) -> str:
    return urdf.origin(xyz, digits=_DIGITS) + urdf.cylinder(radius, length, digits=_DIGITS)


def _mug_parts() -> list[str]:
    radius, wall, height = 0.040, 0.005, 0.081
    parts = [_cylinder(radius, wall, (0.0, 0.0, -height / 2 + wall / 2))]
    segments = 16
    width = 2 * radius * math.tan(math.pi / segments) + 0.001
    for i in range(segments):
        angle = 2 * math.pi * i / segments
        r = radius - wall / 2
        parts.append(_box((wall, width, height), (r * math.cos(angle), r * math.sin(angle), 0.0),
                          angle))
    parts.append(_box((0.010, 0.015, 0.050), (radius + 0.022, 0.0, 0.0)))
    parts.append(_box((0.024, 0.015, 0.008), (radius + 0.010, 0.0, 0.021)))
    parts.append(_box((0.024, 0.015, 0.008), (radius + 0.010, 0.0, -0.021)))
    return parts


def _approximation_parts(name: str) -> tuple[float, list[str]]:
    """Mass (kg) and collision/visual pieces of a built-in approximation (YCB dimensions)."""
    if name == "chips_can":
        return 0.205, [_cylinder(0.0374, 0.2416, (0.0, 0.0, 0.0))]
    if name == "mustard_bottle":
        return 0.603, [_box((0.094, 0.060, 0.150), (0.0, 0.0, -0.020)),
                       _cylinder(0.016, 0.040, (0.0, 0.0, 0.075))]
    if name == "ycb_mug":
        return 0.118, _mug_parts()
    if name == "power_drill":
        # Standing on its battery pack, as it is placed on a workbench: battery at the bottom,
        # the handle rising from it, the barrel across the top.
        return 0.895, [_box((0.180, 0.053, 0.055), (0.0, 0.0, 0.062)),
                       _box((0.045, 0.048, 0.100), (0.030, 0.0, -0.010)),
                       _box((0.085, 0.053, 0.065), (0.030, 0.0, -0.060))]
    if name == "power_drill_lying":
        # Lying on its side, as the YCB scan rests: the same pieces turned by 90 degrees.
        return 0.895, [_box((0.180, 0.055, 0.053), (0.0, 0.062, 0.0)),
                       _box((0.045, 0.100, 0.048), (0.030, -0.010, 0.0)),
                       _box((0.085, 0.065, 0.053), (0.030, -0.060, 0.0))]
    if name == "lego_duplo":
        parts = [_box((0.0634, 0.0318, 0.0192), (0.0, 0.0, -0.0023))]
        for ix in range(4):
            for iy in range(2):
                center = (-0.024 + 0.016 * ix, -0.008 + 0.016 * iy, 0.0095)
                parts.append(_cylinder(0.0048, 0.0046, center))
        return 0.0372, parts
    raise ObjectNotFoundError(f"no built-in approximation for {name!r}")


def approximation_urdf(name: str) -> Path:
    """A cached URDF of the built-in approximation of a YCB object."""
    mass, parts = _approximation_parts(name)
    colour = urdf.material("grey", "0.8 0.6 0.3 1")
    elements = [urdf.inertial(mass, _INERTIA)]
    for part in parts:
        elements += [urdf.visual(part, colour), urdf.collision(part)]
    return _cached(f"{name}_approximation",
                   urdf.robot(f"{name}_approximation", [_base_link(elements)]))
