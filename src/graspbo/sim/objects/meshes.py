"""Meshes of objects: STL to OBJ, V-HACD compounds (cached, of meshes that can enclose a
volume) and the group count of an OBJ.

PyBullet turns a collision mesh stored as one STL into a single convex hull; V-HACD splits a mesh
into convex hulls, one OBJ group each, which PyBullet loads as a compound.
"""

from __future__ import annotations

import hashlib
import math
import struct
import tempfile
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.files import atomic_write
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.console import redirect_fd
from graspbo.sim.objects import ObjectNotFoundError

#: V-HACD voxel resolution: 1e5 decomposes the YCB mug into 25 hulls in about a second;
#: PyBullet's own default (1e6) takes about 20 s for a similar result.
VHACD_RESOLUTION = 100_000


def digest(*parts: bytes) -> str:
    """Short hex digest of byte strings (each ended by a NUL byte): a cache file's name part."""
    sha = hashlib.sha256()
    for part in parts:
        sha.update(part)
        sha.update(b"\0")
    return sha.hexdigest()[:20]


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
        corners: list[tuple[float, float, float]] = []
        for line in data.decode(errors="replace").splitlines():
            words = line.split()
            if words[:1] == ["vertex"]:
                if len(words) < 4:
                    raise ObjectNotFoundError(f"{path}: vertex line {line.strip()!r} has no x y z")
                corners.append((float(words[1]), float(words[2]), float(words[3])))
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


#: Smallest extent across the flattest direction of a mesh's vertices, as a fraction of the
#: widest: below, the mesh is a sheet with no inside (V-HACD did not return on one in 5 min).
FLATNESS_LIMIT = 1e-6


def solid_problem(obj_text: str) -> str | None:
    """Why the OBJ mesh ``obj_text`` cannot enclose a volume, or ``None``: a vertex coordinate
    that is not a finite number, a face on a vertex the file does not have, no face, or all
    vertices in one plane (or line)."""
    vertices: list[list[float]] = []
    faces = 0
    highest = 0  # the highest vertex number a face uses
    for line in obj_text.splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            try:
                vertex = [float(word) for word in words[1:4]]
            except ValueError:
                vertex = []
            if len(vertex) != 3 or not all(map(math.isfinite, vertex)):
                return f"has a vertex that is not three finite numbers ({line.strip()!r})"
            vertices.append(vertex)
        elif words[:1] == ["f"]:
            corners = [corner.split("/")[0] for corner in words[1:]]
            try:
                indices = [int(corner) for corner in corners]
            except ValueError:
                return f"has a face that is not vertex numbers ({line.strip()!r})"
            # a negative number counts back from the last vertex read so far
            if indices and (0 in indices or min(indices) < -len(vertices)):
                return f"has a face on a vertex it does not have ({line.strip()!r})"
            highest = max(highest, *indices, 0)
            faces += 1 if len(indices) >= 3 else 0  # a line written as a face encloses nothing
    if highest > len(vertices):
        return f"has a face on vertex {highest} of its {len(vertices)}"
    if faces == 0:
        return f"holds no surface ({len(vertices)} vertices, 0 faces)"
    if len(vertices) < 4:
        return f"has {len(vertices)} vertices, too few to enclose a volume"
    if is_flat(np.array(vertices)):
        return "is flat: its vertices lie in one plane, with no inside to grasp"
    return None


def is_flat(points: np.ndarray) -> bool:
    """Whether the points ``(n, 3)`` lie in one plane (or line, or point): their smallest
    spread about their mean is at most :data:`FLATNESS_LIMIT` of their largest."""
    spread = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)
    return bool(spread[-1] <= FLATNESS_LIMIT * spread[0])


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

    Raises
    ------
    ObjectNotFoundError
        For a mesh that cannot enclose a volume (:func:`solid_problem`), or one V-HACD could
        not decompose.
    """
    source = mesh.read_bytes()
    key = digest(b"vhacd-v1", str(VHACD_RESOLUTION).encode(), source)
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
        problem = solid_problem(source_obj.read_text(errors="replace"))
        if problem is not None:
            raise ObjectNotFoundError(f"{mesh} {problem}")
        output = work_path / "output.obj"
        with redirect_fd(1, work_path / "vhacd.out"):
            p.vhacd(str(source_obj), str(output), str(work_path / "vhacd.log"),
                    resolution=VHACD_RESOLUTION)
        if not output.is_file() or obj_group_count(output) == 0:
            raise ObjectNotFoundError(f"V-HACD could not decompose {mesh}")
        atomic_write(target, output.read_bytes())
    return target


