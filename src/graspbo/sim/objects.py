"""Object catalogue and loading: pybullet_data objects, YCB objects, any URDF or mesh file.

Catalogue names
---------------
- ``"mug"``, ``"lego"``: objects shipped with pybullet_data (no download needed).
- ``"chips_can"``, ``"mustard_bottle"``, ``"ycb_mug"``, ``"power_drill"``, ``"lego_duplo"``:
  the paper's YCB objects, looked up in a YCB directory (``ycb_dir`` or ``$GRASPBO_YCB_DIR``)
  in either usual layout: ``<name>.urdf`` next to ``0xx_name/google_16k/textured.obj`` with a
  V-HACD collision mesh, or a folder with ``model.urdf`` and ``collision_vhacd.obj``. Without a
  YCB directory they fall back to built-in approximations made of primitive shapes with the
  YCB dimensions and masses, labelled ``approximation=True``.

Collision geometry
------------------
PyBullet turns a collision mesh stored as one STL into a single convex hull, which fills the
mug's cavity and handle hole and blurs the drill. Such objects are decomposed with PyBullet's
V-HACD (run on the visual mesh when there is one) into an OBJ with one hull per group, which
PyBullet loads as a compound; the result and the rewritten URDF are cached (see
:func:`graspbo.sim.cache.cache_dir`). A bare OBJ with several groups is taken as already
decomposed; other bare meshes are decomposed the same way.
"""

from __future__ import annotations

import hashlib
import math
import os
import struct
import tempfile
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import pybullet as p
import pybullet_data

from graspbo.sim.cache import cache_dir
from graspbo.sim.console import redirect_fd

#: Environment variable naming the YCB directory.
YCB_ENV = "GRASPBO_YCB_DIR"
#: Mass given to a bare mesh file, kg (documented default; pass ``mass`` to override).
DEFAULT_MESH_MASS = 0.2
#: Friction coefficient given to a bare mesh file (cardboard/plastic against rubber).
DEFAULT_MESH_FRICTION = 0.5
#: V-HACD voxel resolution: 1e5 decomposes the YCB mug into 25 hulls in about a second;
#: PyBullet's own default (1e6) takes about 20 s for a similar result.
VHACD_RESOLUTION = 100_000

_PYBULLET_DATA = {"mug": "objects/mug.urdf", "lego": "lego/lego.urdf"}


@dataclass(frozen=True)
class _YcbEntry:
    folders: tuple[str, ...]
    urdfs: tuple[str, ...]


_YCB = {
    "chips_can": _YcbEntry(("chips_can", "001_chips_can", "YcbChipsCan"),
                           ("model_vhacd_visual.urdf", "model.urdf", "chips_can.urdf")),
    "mustard_bottle": _YcbEntry(("mustard_bottle", "006_mustard_bottle", "YcbMustardBottle"),
                                ("mustard_bottle.urdf", "model.urdf")),
    "ycb_mug": _YcbEntry(("mug", "025_mug", "ycb_mug", "YcbMug"), ("mug.urdf", "model.urdf")),
    "power_drill": _YcbEntry(("power_drill", "035_power_drill", "YcbPowerDrill"),
                             ("power_drill.urdf", "model.urdf")),
    "lego_duplo": _YcbEntry(("lego_duplo", "073-a_lego_duplo", "a_lego_duplo"),
                            ("a_lego_duplo.urdf", "lego_duplo.urdf", "model.urdf")),
}


class ObjectNotFoundError(ValueError):
    """An object name or path could not be resolved to loadable geometry."""


@dataclass(frozen=True)
class ObjectModel:
    """An object ready to load: a URDF and where it came from.

    Parameters
    ----------
    name : str
        Catalogue name or file stem.
    urdf : Path
        URDF to load (possibly one generated in the cache).
    source : str
        Where the geometry comes from (a file path, ``"pybullet_data"``, ``"built-in
        approximation"``).
    approximation : bool
        True when the geometry is a built-in stand-in, not the real object's mesh.
    """

    name: str
    urdf: Path
    source: str
    approximation: bool = False

    @property
    def label(self) -> str:
        """Name for display; approximations say so."""
        return f"{self.name} (built-in approximation)" if self.approximation else self.name

    def load(self, client: int, position: tuple[float, float, float],
             orientation: tuple[float, float, float, float]) -> int:
        """Load the object into a client; return its body id."""
        return p.loadURDF(str(self.urdf), list(position), list(orientation),
                          physicsClientId=client)


def catalogue_names() -> tuple[str, ...]:
    """Every name :func:`load_object` accepts besides file paths."""
    return (*_PYBULLET_DATA, *_YCB)


def load_object(name_or_path: str | Path, *, ycb_dir: str | Path | None = None,
                mass: float | None = None) -> ObjectModel:
    """Resolve a catalogue name or a ``.urdf``/``.obj``/``.stl`` path to an :class:`ObjectModel`.

    Parameters
    ----------
    name_or_path : str or Path
        A name from :func:`catalogue_names` or a file path.
    ycb_dir : str or Path or None
        YCB directory; ``None`` uses ``$GRASPBO_YCB_DIR`` when set.
    mass : float or None
        Mass of a bare mesh file, kg (default :data:`DEFAULT_MESH_MASS`); URDFs keep theirs.

    Raises
    ------
    ObjectNotFoundError
        Unknown name, missing file, a YCB directory without the object, or an unsupported
        file type.
    """
    text = str(name_or_path)
    if text in _PYBULLET_DATA:
        urdf = Path(pybullet_data.getDataPath()) / _PYBULLET_DATA[text]
        return ObjectModel(text, urdf, "pybullet_data")
    if text in _YCB:
        directory = ycb_dir if ycb_dir is not None else os.environ.get(YCB_ENV)
        if directory:
            urdf = _find_ycb(text, Path(directory).expanduser())
            return ObjectModel(text, prepare_urdf(urdf), str(urdf))
        return ObjectModel(text, _approximation_urdf(text), "built-in approximation",
                           approximation=True)
    path = Path(text).expanduser()
    suffix = path.suffix.lower()
    if suffix not in (".urdf", ".obj", ".stl"):
        raise ObjectNotFoundError(
            f"unknown object {text!r}: give one of {', '.join(catalogue_names())} "
            "or a path to a .urdf, .obj or .stl file"
        )
    if not path.is_file():
        raise ObjectNotFoundError(f"object file {path} does not exist")
    if suffix == ".urdf":
        return ObjectModel(path.stem, prepare_urdf(path), str(path))
    if mass is not None and not mass > 0.0:
        raise ValueError(f"mass must be positive, got {mass}")
    return ObjectModel(path.stem, _mesh_urdf(path, mass or DEFAULT_MESH_MASS), str(path))


def _find_ycb(name: str, directory: Path) -> Path:
    if not directory.is_dir():
        raise ObjectNotFoundError(f"YCB directory {directory} does not exist")
    entry = _YCB[name]
    candidates = [directory / folder / urdf for folder in entry.folders for urdf in entry.urdfs]
    candidates += [directory / urdf for urdf in entry.urdfs if urdf != "model.urdf"]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise ObjectNotFoundError(
        f"YCB object {name!r} not found in {directory}: looked for "
        f"{', '.join(str(c.relative_to(directory)) for c in candidates)}"
    )


# ---------------------------------------------------------------------- meshes and V-HACD
def _digest(*parts: bytes) -> str:
    sha = hashlib.sha256()
    for part in parts:
        sha.update(part)
        sha.update(b"\0")
    return sha.hexdigest()[:20]


def _atomic_write(path: Path, data: str | bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".")
    with os.fdopen(handle, "wb") as stream:
        stream.write(data.encode() if isinstance(data, str) else data)
    os.replace(tmp, path)


def obj_group_count(path: Path) -> int:
    """Number of ``o``/``g`` groups in an OBJ file (each loads as one convex hull)."""
    count = 0
    with path.open("rb") as stream:
        for line in stream:
            if line.startswith((b"o ", b"g ")):
                count += 1
    return count


def stl_to_obj(path: Path) -> str:
    """OBJ text of a binary or ASCII STL's triangles (vertices merged exactly)."""
    data = path.read_bytes()
    triangles: list[tuple[tuple[float, float, float], ...]] = []
    binary_size = 84 + 50 * struct.unpack("<I", data[80:84])[0] if len(data) >= 84 else -1
    if binary_size == len(data):
        count = struct.unpack("<I", data[80:84])[0]
        for index in range(count):
            values = struct.unpack("<12f", data[84 + 50 * index: 84 + 50 * index + 48])
            triangles.append((values[3:6], values[6:9], values[9:12]))
    else:
        corners = []
        for line in data.decode(errors="replace").splitlines():
            words = line.split()
            if words[:1] == ["vertex"]:
                corners.append(tuple(float(v) for v in words[1:4]))
        triangles = [tuple(corners[i:i + 3]) for i in range(0, len(corners) - 2, 3)]
    if not triangles:
        raise ObjectNotFoundError(f"{path} holds no triangles")
    index_of: dict[tuple[float, float, float], int] = {}
    lines = []
    faces = []
    for triangle in triangles:
        face = []
        for vertex in triangle:
            if vertex not in index_of:
                index_of[vertex] = len(index_of) + 1
                lines.append("v {:.9g} {:.9g} {:.9g}".format(*vertex))
            face.append(index_of[vertex])
        if len(set(face)) == 3:
            faces.append("f {} {} {}".format(*face))
    return "\n".join([*lines, *faces]) + "\n"


def vhacd_compound(mesh: Path) -> Path:
    """V-HACD decomposition of a mesh into an OBJ with one convex hull per group, cached.

    Parameters
    ----------
    mesh : Path
        An ``.obj`` or ``.stl`` file (an STL is converted to OBJ first).

    Returns
    -------
    Path
        The cached compound OBJ (same coordinates and units as ``mesh``).
    """
    source = mesh.read_bytes()
    key = _digest(b"vhacd-v1", str(VHACD_RESOLUTION).encode(), source)
    target = cache_dir() / "vhacd" / f"{mesh.stem}_{key}.obj"
    if target.is_file():
        return target
    with tempfile.TemporaryDirectory(prefix="graspbo_vhacd_") as work:
        work_path = Path(work)
        if mesh.suffix.lower() == ".stl":
            source_obj = work_path / "input.obj"
            source_obj.write_text(stl_to_obj(mesh))
        else:
            source_obj = mesh
        output = work_path / "output.obj"
        with redirect_fd(1, work_path / "vhacd.out"):
            p.vhacd(str(source_obj), str(output), str(work_path / "vhacd.log"),
                    resolution=VHACD_RESOLUTION)
        if not output.is_file() or obj_group_count(output) == 0:
            raise ObjectNotFoundError(f"V-HACD could not decompose {mesh}")
        _atomic_write(target, output.read_bytes())
    return target


# ---------------------------------------------------------------------- URDF preparation
def _resolve(filename: str, base: Path) -> Path:
    if filename.startswith("package://"):
        raise ObjectNotFoundError(f"package:// mesh paths are not supported ({filename})")
    path = Path(filename)
    return path if path.is_absolute() else (base / path).resolve()


def prepare_urdf(urdf: Path) -> Path:
    """A loadable copy of a URDF in the cache: absolute mesh paths, compound collisions.

    Missing visual meshes are replaced by the link's collision mesh (PyBullet refuses a URDF
    whose visual mesh is missing); an STL collision mesh is replaced by its V-HACD compound,
    computed from the link's visual OBJ when present (finer than the STL hull).
    """
    urdf = urdf.resolve()
    base = urdf.parent
    tree = ElementTree.parse(urdf)
    for link in tree.getroot().iter("link"):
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
                raise ObjectNotFoundError(f"collision mesh {path} of {urdf} does not exist")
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
                raise ObjectNotFoundError(f"visual mesh {path} of {urdf} does not exist")
    text = ElementTree.tostring(tree.getroot(), encoding="unicode")
    target = cache_dir() / "urdf" / f"{urdf.stem}_{_digest(str(urdf).encode(), text.encode())}.urdf"
    if not target.is_file():
        _atomic_write(target, text)
    return target


def _mesh_urdf(mesh: Path, mass: float) -> Path:
    mesh = mesh.resolve()
    if mesh.suffix.lower() == ".obj" and obj_group_count(mesh) > 1:
        collision = mesh
    else:
        collision = vhacd_compound(mesh)
    visual = mesh if mesh.suffix.lower() == ".obj" else collision
    text = (
        f'<?xml version="1.0"?>\n<robot name="{mesh.stem}">\n  <link name="base_link">\n'
        f'    <contact><lateral_friction value="{DEFAULT_MESH_FRICTION}"/></contact>\n'
        f'    <inertial><mass value="{mass:.6g}"/>'
        '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>\n'
        f'    <visual><geometry><mesh filename="{visual}"/></geometry></visual>\n'
        f'    <collision><geometry><mesh filename="{collision}"/></geometry></collision>\n'
        "  </link>\n</robot>\n"
    )
    target = cache_dir() / "urdf" / f"{mesh.stem}_{_digest(text.encode())}.urdf"
    if not target.is_file():
        _atomic_write(target, text)
    return target


# ---------------------------------------------------------------------- approximations
def _box(size: tuple[float, float, float], xyz: tuple[float, float, float]) -> str:
    return (f'<origin xyz="{xyz[0]:.5g} {xyz[1]:.5g} {xyz[2]:.5g}"/>'
            f'<geometry><box size="{size[0]:.5g} {size[1]:.5g} {size[2]:.5g}"/></geometry>')


def _cylinder(radius: float, length: float, xyz: tuple[float, float, float]) -> str:
    return (f'<origin xyz="{xyz[0]:.5g} {xyz[1]:.5g} {xyz[2]:.5g}"/>'
            f'<geometry><cylinder radius="{radius:.5g}" length="{length:.5g}"/></geometry>')


def _mug_parts() -> list[str]:
    radius, wall, height = 0.040, 0.005, 0.081
    parts = [_cylinder(radius, wall, (0.0, 0.0, -height / 2 + wall / 2))]
    segments = 16
    width = 2 * radius * math.tan(math.pi / segments) + 0.001
    for i in range(segments):
        angle = 2 * math.pi * i / segments
        r = radius - wall / 2
        parts.append(
            f'<origin xyz="{r * math.cos(angle):.5g} {r * math.sin(angle):.5g} 0" '
            f'rpy="0 0 {angle:.5g}"/>'
            f'<geometry><box size="{wall:.5g} {width:.5g} {height:.5g}"/></geometry>'
        )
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
        # Lying on its side, as the YCB scan rests: barrel, handle and battery pack.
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


def _approximation_urdf(name: str) -> Path:
    mass, parts = _approximation_parts(name)
    pieces = "".join(
        f"    <visual>{part}<material name=\"grey\"><color rgba=\"0.8 0.6 0.3 1\"/></material>"
        f"</visual>\n    <collision>{part}</collision>\n"
        for part in parts
    )
    text = (
        f'<?xml version="1.0"?>\n<robot name="{name}_approximation">\n'
        '  <link name="base_link">\n'
        f'    <contact><lateral_friction value="{DEFAULT_MESH_FRICTION}"/></contact>\n'
        f'    <inertial><mass value="{mass}"/>'
        '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>\n'
        f"{pieces}  </link>\n</robot>\n"
    )
    target = cache_dir() / "urdf" / f"{name}_approximation_{_digest(text.encode())}.urdf"
    if not target.is_file():
        _atomic_write(target, text)
    return target
