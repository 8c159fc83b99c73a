"""Capability maps on disk: the ``.npz`` format, cache keys and the build-or-load entry point.

Maps are saved as ``.npz`` in the cache directory under a key that hashes the arm file, its
mount, the palm mount and the map parameters, and are loaded instead of rebuilt later.
"""

from __future__ import annotations

import hashlib
import json
import logging
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.files import atomic_writer
from graspbo.sim.arm.capability_map import (
    CapabilityMap,
    CapabilityMapError,
    CapabilitySpec,
    ProgressCallback,
    build_capability_map,
    map_region,
)
from graspbo.sim.arm.kinematics import SerialChain
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.world import TableSpec

#: Version of the saved map layout; bump it when the format or construction changes.
MAP_FORMAT = 1

#: Where :func:`capability_map_for` says (level INFO) that it builds a map, which takes a while;
#: the library prints nothing itself, a command line shows the message by handling this logger.
LOG = logging.getLogger(__name__)


def save_map(capability_map: CapabilityMap, path: str | Path) -> Path:
    """Write a map as a compressed ``.npz`` (atomically); return the path."""
    path = Path(path)
    meta = {"format": MAP_FORMAT, "key": capability_map.key,
            "build_seconds": capability_map.build_seconds}
    with atomic_writer(path) as handle:
        np.savez_compressed(handle, lower=capability_map.lower,
                            voxel_size=capability_map.voxel_size,
                            reached=np.packbits(capability_map.reached.ravel()),
                            reached_shape=np.array(capability_map.reached.shape),
                            witness=capability_map.witness, meta=json.dumps(meta))
    return path


def load_map(path: str | Path) -> CapabilityMap:
    """Read a map written by :func:`save_map`.

    Raises
    ------
    CapabilityMapError
        If the file is missing, unreadable or of another format version.
    """
    path = Path(path)
    try:
        with np.load(path) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != MAP_FORMAT:
                raise CapabilityMapError(
                    f"{path}: map format {meta.get('format')} is not {MAP_FORMAT}; rebuild it"
                )
            shape = tuple(int(n) for n in data["reached_shape"])
            reached = np.unpackbits(data["reached"], count=int(np.prod(shape))).astype(bool)
            return CapabilityMap(lower=np.array(data["lower"], dtype=float),
                                 voxel_size=float(data["voxel_size"]),
                                 reached=reached.reshape(shape), witness=np.array(data["witness"]),
                                 key=str(meta.get("key", "")),
                                 build_seconds=float(meta.get("build_seconds", 0.0)))
    except (OSError, KeyError, ValueError) as error:
        if isinstance(error, CapabilityMapError):
            raise
        raise CapabilityMapError(f"cannot read capability map {path}: {error}") from error


def map_key(description_hash: str, lower: np.ndarray, shape: tuple[int, int, int],
            spec: CapabilitySpec) -> str:
    """Cache key of a map: the arm description hash, the volume and the map parameters."""
    payload = json.dumps({
        "format": MAP_FORMAT, "arm": description_hash, "lower": np.round(lower, 9).tolist(),
        "shape": list(shape), "voxel": spec.voxel_size, "directions": spec.n_directions,
        "rolls": spec.n_rolls, "samples": spec.n_samples, "seed": spec.seed,
    }, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def map_path(key: str, directory: str | Path | None = None) -> Path:
    """Where the map with a key is cached: ``<cache dir>/capability/capability_<key>.npz``."""
    root = Path(directory) if directory is not None else cache_dir()
    return root / "capability" / f"capability_{key}.npz"


def table_region(table: TableSpec, spec: CapabilitySpec
                 ) -> tuple[np.ndarray, tuple[int, int, int]]:
    """Corner and voxel counts of the mapped volume over a table's top (see :func:`map_region`)."""
    half = np.array(table.size[:2]) / 2.0
    centre = np.array(table.center, dtype=float)
    return map_region(centre - half, centre + half, table.top_height, spec)


def cached_map_path(arm: ArmSpec, table: TableSpec, palm_thickness: float,
                    spec: CapabilitySpec, directory: str | Path | None = None) -> Path:
    """Where the map of an arm beside a table is cached (whether or not it exists yet)."""
    lower, shape = table_region(table, spec)
    return map_path(map_key(arm.description_hash(table, palm_thickness), lower, shape, spec),
                    directory)


def capability_map_for(arm: ArmSpec, table: TableSpec, palm_thickness: float,
                       spec: CapabilitySpec | None = None, *, directory: str | Path | None = None,
                       cache: bool = True, rebuild: bool = False,
                       progress: ProgressCallback | None = None) -> CapabilityMap:
    """The capability map of an arm beside a table: loaded from the cache, else built.

    Parameters
    ----------
    arm : ArmSpec
        The arm and its mount.
    table : TableSpec
        The workbench; the map covers the volume over its top.
    palm_thickness : float
        Palm thickness of the mounted hand, metres.
    spec : CapabilitySpec, optional
        Resolution and sampling; default ``CapabilitySpec()``.
    directory : path, optional
        Cache root instead of :func:`graspbo.cache.cache_dir`.
    cache : bool
        Load from and save to the cache (default true).
    rebuild : bool
        Build even when a cached map exists (and overwrite it).
    progress : callable, optional
        Build progress callback, see :func:`build_capability_map`.

    A build is announced on :data:`LOG` first.
    """
    spec = spec or CapabilitySpec()
    lower, shape = table_region(table, spec)
    key = map_key(arm.description_hash(table, palm_thickness), lower, shape, spec)
    path = map_path(key, directory)
    if cache and not rebuild and path.exists():
        try:
            return load_map(path)
        except CapabilityMapError:
            pass  # an unreadable or outdated file is rebuilt and overwritten below
    LOG.info("building the arm's capability map (about 15 s, cached afterwards)...")
    chain = SerialChain.from_urdf(arm.urdf_path)
    built = build_capability_map(chain, arm.base_transform(table), arm.palm_mount(palm_thickness),
                                 lower, shape, spec, key=key, progress=progress)
    if cache:
        save_map(built, path)
    return built
