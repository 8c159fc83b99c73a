"""Object catalogue and loading: pybullet_data objects, YCB objects, any URDF or mesh file.

Catalogue names
---------------
- ``"mug"``, ``"lego"``: objects shipped with pybullet_data (no download needed).
- ``"chips_can"``, ``"mustard_bottle"``, ``"ycb_mug"``, ``"power_drill"``, ``"lego_duplo"``:
  the paper's YCB objects (``power_drill`` standing on its battery pack, as a drill is placed
  on a workbench; ``"power_drill_lying"`` is the YCB scan's pose, on its side, 57 mm high),
  looked up in a YCB directory (``ycb_dir``, ``$GRASPBO_YCB_DIR``, or the folder
  ``graspbo ycb fetch`` fills)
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
:func:`graspbo.cache.cache_dir`). A bare OBJ with several groups is taken as already
decomposed; other bare meshes are decomposed the same way. Meshes are handled in
:mod:`graspbo.sim.objects.meshes`, the URDFs written in :mod:`graspbo.sim.objects.urdf`.
"""

from __future__ import annotations

import difflib
import math
import os
import re
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import pybullet_data

from graspbo.sim.bullet import pybullet as p
from graspbo.sim.console import redirect_fd
from graspbo.sim.objects import ObjectNotFoundError
from graspbo.sim.objects.urdf import approximation_urdf, mesh_urdf, prepare_urdf
from graspbo.ycb import default_ycb_dir

#: Environment variable naming the YCB directory.
YCB_ENV = "GRASPBO_YCB_DIR"
#: Mass given to a bare mesh file, kg (documented default; pass ``mass`` to override).
DEFAULT_MESH_MASS = 0.2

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
    "power_drill": _YcbEntry(("power_drill_upright", "YcbPowerDrill"), ("model.urdf",)),
    "power_drill_lying": _YcbEntry(("power_drill", "035_power_drill"),
                                   ("power_drill.urdf", "model.urdf")),
    "lego_duplo": _YcbEntry(("lego_duplo", "073-a_lego_duplo", "a_lego_duplo"),
                            ("a_lego_duplo.urdf", "lego_duplo.urdf", "model.urdf")),
}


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
    scale : float
        Uniform scale applied when loading (a mesh in other units, or an object of the wrong
        size), default 1.
    """

    name: str
    urdf: Path
    source: str
    approximation: bool = False
    scale: float = 1.0

    @property
    def label(self) -> str:
        """Name for display; approximations say so."""
        return f"{self.name} (built-in approximation)" if self.approximation else self.name

    def load(self, client: int, position: tuple[float, float, float],
             orientation: tuple[float, float, float, float]) -> int:
        """Load the object into a client; return its body id.

        Raises
        ------
        ObjectNotFoundError
            When PyBullet cannot load the object's URDF.
        """
        with tempfile.TemporaryDirectory() as folder:
            said = Path(folder) / "pybullet.out"
            try:
                with redirect_fd(1, said):  # PyBullet's importer reports on stdout
                    body: int = p.loadURDF(str(self.urdf), list(position), list(orientation),
                                           globalScaling=float(self.scale),
                                           physicsClientId=client)
            except p.error as error:
                reasons = _importer_errors(said.read_text(errors="replace")) or str(error)
                raise ObjectNotFoundError(
                    f"PyBullet cannot load {self.source}: {reasons}") from None
        return body

    def scaled(self, scale: float) -> ObjectModel:
        """The same object loaded ``scale`` times larger.

        Raises
        ------
        ValueError
            For a scale that is not finite and positive.
        """
        if not (math.isfinite(scale) and scale > 0.0):
            raise ValueError(f"scale must be finite and positive, got {scale}")
        return replace(self, scale=float(scale))


def _importer_errors(output: str) -> str:
    """The messages of PyBullet's URDF importer's errors in its console ``output``, as one
    line (each ``b3Error[file,line]:`` marker opens a piece of a message; its warnings are
    left out)."""
    pieces = re.split(r"(b3(?:Error|Warning)\[[^\]]*\]:)", output)
    errors = [text for marker, text in zip(pieces[1::2], pieces[2::2], strict=True)
              if marker.startswith("b3Error")]
    return " ".join(" ".join(errors).split())


def catalogue_names() -> tuple[str, ...]:
    """Every name :func:`load_object` accepts besides file paths."""
    return (*_PYBULLET_DATA, *_YCB)


def closest_name(text: str) -> str | None:
    """The catalogue name ``text`` was most likely meant to be, or ``None``.

    ``text`` is compared (:func:`difflib.get_close_matches`) with the catalogue names and the
    YCB set's own names of the catalogue's YCB objects (their folder names, such as
    ``006_mustard_bottle`` or ``YcbMustardBottle``), each standing for its catalogue name.
    """
    meant = {folder: name for name, entry in _YCB.items() for folder in entry.folders}
    meant.update({name: name for name in catalogue_names()})
    matches = difflib.get_close_matches(text, meant, n=1)
    return meant[matches[0]] if matches else None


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
        fetched = default_ycb_dir()  # what ``graspbo ycb fetch`` downloaded, if anything
        if fetched is not None:
            try:
                urdf = _find_ycb(text, fetched)
            except ObjectNotFoundError:
                pass  # not fetched: the approximation below
            else:
                return ObjectModel(text, prepare_urdf(urdf), str(urdf))
        return ObjectModel(text, approximation_urdf(text), "built-in approximation",
                           approximation=True)
    path = Path(text).expanduser()
    suffix = path.suffix.lower()
    if suffix not in (".urdf", ".obj", ".stl"):
        guess = closest_name(text)
        raise ObjectNotFoundError(
            f"unknown object {text!r}{'' if guess is None else f' (did you mean {guess!r}?)'}: "
            f"give one of {', '.join(catalogue_names())} or a path to a .urdf, .obj or .stl file"
        )
    if not path.is_file():
        raise ObjectNotFoundError(f"object file {path} does not exist")
    if suffix == ".urdf":
        return ObjectModel(path.stem, prepare_urdf(path), str(path))
    if mass is not None and not mass > 0.0:
        raise ValueError(f"mass must be positive, got {mass}")
    return ObjectModel(path.stem, mesh_urdf(path, mass or DEFAULT_MESH_MASS), str(path))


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
