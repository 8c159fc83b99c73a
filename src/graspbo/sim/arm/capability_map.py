"""Capability (reachability) map of the arm over the workbench (Zacharias 2007, Porges 2014).

The work volume above the table is split into cubic voxels. Each voxel carries a set of
approach directions spread evenly over the sphere (a Fibonacci spiral) and, for each
direction, a number of rolls of the palm about it; together they form the voxel's orientation
cells. A cell is *reached* when some joint vector within the limits puts the palm in the voxel
with that approach direction and roll. The reachability index of a voxel is the share of its
cells that are reached.

The map is built by forward-kinematics sampling: joint vectors of all joints but the last are
drawn uniformly within the limits, and the last joint (which turns the palm about the flange
axis) is swept over its range, so each sample covers every roll it can reach. This is Porges'
FK construction; it needs no IK call and builds a 5 cm map in tens of seconds. Every reached
(voxel, direction) also keeps one joint vector that reached it (its *witness*), a good seed for
the exact IK that follows a map lookup.

Saving, loading and the cache of built maps are in :mod:`graspbo.sim.arm.capability_cache`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspbo.sim.arm.kinematics import SerialChain
from graspbo.transforms import axis_angle

ProgressCallback = Callable[[int, int], None]


class CapabilityMapError(ValueError):
    """A capability map file or its parameters cannot be used."""


@dataclass(frozen=True)
class CapabilitySpec:
    """Resolution and sampling of a capability map.

    Parameters
    ----------
    voxel_size : float
        Edge of a voxel, metres; default 0.05.
    n_directions : int
        Approach directions per voxel, spread over the sphere; default 32.
    n_rolls : int
        Palm rolls about each direction; default 8.
    n_samples : int
        Joint vectors drawn for the first ``dof - 1`` joints; each is swept over
        ``2 * n_rolls`` values of the last joint. Default 4,000,000.
    height : float
        Top of the mapped volume above the table top, metres; default 0.6.
    depth : float
        Bottom of the mapped volume below the table top, metres; default 0.05 (so that poses
        just under the top are mapped and fail on the workbench check, not on the map).
    seed : int
        Seed of the joint samples; default 0.
    batch : int
        Joint vectors per vectorised batch; default 50,000.
    """

    voxel_size: float = 0.05
    n_directions: int = 32
    n_rolls: int = 8
    n_samples: int = 4_000_000
    height: float = 0.6
    depth: float = 0.05
    seed: int = 0
    batch: int = 50_000

    def __post_init__(self) -> None:
        if not (0.005 <= self.voxel_size <= 0.5):
            raise CapabilityMapError(f"voxel_size must be in [0.005, 0.5] m, got "
                                     f"{self.voxel_size}")
        if not (4 <= self.n_directions <= 1000):
            raise CapabilityMapError(f"n_directions must be in [4, 1000], got "
                                     f"{self.n_directions}")
        if not (1 <= self.n_rolls <= 64):
            raise CapabilityMapError(f"n_rolls must be in [1, 64], got {self.n_rolls}")
        if self.n_samples < 1 or self.batch < 1:
            raise CapabilityMapError("n_samples and batch must be positive")
        if self.height <= 0 or self.depth < 0:
            raise CapabilityMapError("height must be positive and depth non-negative")

    @classmethod
    def coarse(cls) -> CapabilitySpec:
        """A quick map (15-30 s to build on one core): 5 cm voxels, 32 directions x 4 rolls,
        8 million samples."""
        return cls(n_rolls=4, n_samples=8_000_000)


def fibonacci_directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (golden-angle spiral), shape (n, 3)."""
    i = np.arange(n) + 0.5
    polar = np.arccos(1.0 - 2.0 * i / n)
    azimuth = math.pi * (1.0 + math.sqrt(5.0)) * i
    return np.stack([np.cos(azimuth) * np.sin(polar), np.sin(azimuth) * np.sin(polar),
                     np.cos(polar)], axis=1)


def roll_references(directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``u, v`` perpendicular to each direction (roll 0 is along ``u``)."""
    helper = np.where(np.abs(directions[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(directions, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return u, np.cross(directions, u)


@dataclass(frozen=True, eq=False)
class CapabilityMap:
    """A built capability map.

    Parameters
    ----------
    lower : ndarray, shape (3,)
        World corner of the mapped volume (lowest x, y, z), metres.
    voxel_size : float
        Voxel edge, metres.
    reached : ndarray of bool, shape (nx, ny, nz, n_directions, n_rolls)
        Which orientation cells of each voxel some configuration reached.
    witness : ndarray of float16, shape (nx, ny, nz, n_directions, dof)
        One joint vector per reached (voxel, direction), NaN where none.
    key : str
        Cache key (hash of the arm description, its mount and the map parameters).
    build_seconds : float
        Wall time the construction took.
    """

    lower: np.ndarray
    voxel_size: float
    reached: np.ndarray
    witness: np.ndarray
    key: str = ""
    build_seconds: float = 0.0

    def __post_init__(self) -> None:
        if self.reached.ndim != 5 or self.witness.ndim != 5:
            raise CapabilityMapError("reached and witness must be 5-dimensional")
        if self.witness.shape[:4] != self.reached.shape[:4]:
            raise CapabilityMapError("witness and reached disagree in shape")

    @property
    def shape(self) -> tuple[int, int, int]:
        """Number of voxels along x, y, z."""
        nx, ny, nz = self.reached.shape[:3]
        return nx, ny, nz

    @property
    def upper(self) -> np.ndarray:
        """World corner opposite :attr:`lower`."""
        return self.lower + self.voxel_size * np.array(self.shape)

    @property
    def n_directions(self) -> int:
        """Approach directions per voxel."""
        return self.reached.shape[3]

    @property
    def n_rolls(self) -> int:
        """Rolls per direction."""
        return self.reached.shape[4]

    @property
    def directions(self) -> np.ndarray:
        """The approach directions, shape (n_directions, 3)."""
        return fibonacci_directions(self.n_directions)

    @property
    def voxel_index(self) -> np.ndarray:
        """Reachability index of every voxel (share of reached cells), shape (nx, ny, nz)."""
        return self.reached.mean(axis=(3, 4))

    def voxel_centres(self) -> np.ndarray:
        """World centres of all voxels, shape (nx, ny, nz, 3)."""
        axes = [self.lower[k] + self.voxel_size * (np.arange(n) + 0.5)
                for k, n in enumerate(self.shape)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)

    def cells(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Voxel, direction and roll cells of palm poses.

        Parameters
        ----------
        frames : ndarray, shape (n, 4, 4)
            World palm poses (approach direction = frame z axis, roll from the frame x axis).

        Returns
        -------
        voxel : ndarray of int, shape (n, 3)
        inside : ndarray of bool, shape (n,)
            The position lies in the mapped volume.
        direction, roll : ndarray of int, shape (n,)
        """
        return _cells(frames, self.lower, self.voxel_size, np.array(self.shape),
                      self.directions, self.n_rolls)

    def index(self, position: np.ndarray) -> float:
        """Reachability index of the voxel containing a world position (0 outside the map)."""
        voxel = np.floor((np.asarray(position) - self.lower) / self.voxel_size).astype(int)
        if np.any(voxel < 0) or np.any(voxel >= np.array(self.shape)):
            return 0.0
        return float(self.reached[tuple(voxel)].mean())

    def contains(self, position: np.ndarray) -> bool:
        """True when a world position lies inside the mapped volume."""
        position = np.asarray(position)
        return bool(np.all(position >= self.lower) and np.all(position < self.upper))

    def pose_index(self, frame: np.ndarray) -> float:
        """Reachability of one palm pose, interpolated in position and direction.

        The reached flags of the pose's roll cell are interpolated trilinearly between the
        centres of the eight voxels around the position (voxels outside the map count as
        unreached) and, in direction, between the three map directions nearest the approach
        axis (weights falling linearly with the angle to each), so the value falls from 1 to 0
        across the boundary of the reachable set instead of jumping at cell faces. Returns 0
        outside the mapped volume.
        """
        frame = np.asarray(frame, dtype=float)
        if not self.contains(frame[:3, 3]):
            return 0.0
        directions = self.directions
        angles = np.arccos(np.clip(directions @ frame[:3, 2], -1.0, 1.0))
        nearest = np.argsort(angles)[:3]
        weights = np.maximum(angles[nearest[-1]] - angles[nearest], 0.0) + 1e-12
        weights /= weights.sum()
        rolls = _roll_cells(np.repeat(frame[None, :3, 0], len(nearest), axis=0), nearest,
                            directions, self.n_rolls)
        scaled = (frame[:3, 3] - self.lower) / self.voxel_size - 0.5
        base = np.floor(scaled).astype(int)
        fraction = scaled - base
        shape = np.array(self.shape)
        value = 0.0
        for corner in np.ndindex(2, 2, 2):
            offset = np.array(corner)
            voxel = base + offset
            weight = float(np.prod(np.where(offset == 1, fraction, 1.0 - fraction)))
            if weight == 0.0 or np.any(voxel < 0) or np.any(voxel >= shape):
                continue
            flags = self.reached[voxel[0], voxel[1], voxel[2], nearest, rolls]
            value += weight * float(weights @ flags)
        return value

    def witness_for(self, frame: np.ndarray) -> np.ndarray | None:
        """A joint vector that reached the pose's (voxel, direction), or ``None``."""
        voxel, inside, direction, _ = self.cells(np.asarray(frame, dtype=float)[None])
        if not inside[0]:
            return None
        q = self.witness[(*voxel[0], direction[0])].astype(float)
        return None if np.any(np.isnan(q)) else q


def _cells(frames: np.ndarray, lower: np.ndarray, voxel_size: float, shape: np.ndarray,
           directions: np.ndarray, n_rolls: int
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    voxel = np.floor((frames[:, :3, 3] - lower) / voxel_size).astype(int)
    inside = np.all((voxel >= 0) & (voxel < shape), axis=1)
    direction = np.argmax(frames[:, :3, 2] @ directions.T, axis=1)
    return voxel, inside, direction, _roll_cells(frames[:, :3, 0], direction, directions,
                                                 n_rolls)


def _roll_cells(x_axes: np.ndarray, direction: np.ndarray, directions: np.ndarray,
                n_rolls: int) -> np.ndarray:
    u, v = roll_references(directions)
    angle = np.arctan2(np.einsum("ij,ij->i", x_axes, v[direction]),
                       np.einsum("ij,ij->i", x_axes, u[direction]))
    return np.floor((angle + np.pi) / (2.0 * np.pi) * n_rolls).astype(int) % n_rolls


def map_region(table_lower_xy: np.ndarray, table_upper_xy: np.ndarray, top_height: float,
               spec: CapabilitySpec) -> tuple[np.ndarray, tuple[int, int, int]]:
    """Corner and voxel counts of the volume over a table top, padded to whole voxels."""
    lower = np.array([table_lower_xy[0], table_lower_xy[1], top_height - spec.depth])
    extent = np.array([table_upper_xy[0] - table_lower_xy[0],
                       table_upper_xy[1] - table_lower_xy[1], spec.height + spec.depth])
    counts = np.maximum(1, np.ceil(extent / spec.voxel_size - 1e-9).astype(int))
    return lower, (int(counts[0]), int(counts[1]), int(counts[2]))


def build_capability_map(chain: SerialChain, base: np.ndarray, mount: np.ndarray,
                         lower: np.ndarray, shape: tuple[int, int, int], spec: CapabilitySpec,
                         *, key: str = "", progress: ProgressCallback | None = None
                         ) -> CapabilityMap:
    """Build a map by forward-kinematics sampling.

    Parameters
    ----------
    chain : SerialChain
        The arm's kinematics (its last joint is swept, the others sampled).
    base : ndarray, shape (4, 4)
        World pose of the arm's base link.
    mount : ndarray, shape (4, 4)
        Last link frame to palm frame.
    lower, shape
        Corner and voxel counts of the mapped volume (see :func:`map_region`).
    spec : CapabilitySpec
        Resolution and sampling.
    key : str
        Cache key stored with the map.
    progress : callable, optional
        Called as ``progress(done, total)`` with sample counts after every batch.

    Returns
    -------
    CapabilityMap
    """
    start = time.perf_counter()
    rng = np.random.default_rng(spec.seed)
    lower = np.asarray(lower, dtype=float)
    shape_array = np.array(shape)
    directions = fibonacci_directions(spec.n_directions)
    reached = np.zeros((*shape, spec.n_directions, spec.n_rolls), dtype=bool)
    witness = np.full((*shape, spec.n_directions, chain.dof), np.nan, dtype=np.float16)
    sweep = np.linspace(chain.lower[-1], chain.upper[-1], 2 * spec.n_rolls)
    last_rotations = axis_angle(chain.axes[-1], sweep)
    # When the palm sits on the last joint's axis, facing along it, that joint only rolls the
    # palm: position and direction are computed once per sample and the x axis is rotated.
    axis = chain.axes[-1]
    axial = (abs(abs(float(mount[:3, 2] @ axis)) - 1.0) < 1e-9
             and np.linalg.norm(np.cross(mount[:3, 3], axis)) < 1e-9)
    sign = float(np.sign(mount[:3, 2] @ axis))
    done = 0
    while done < spec.n_samples:
        count = min(spec.batch, spec.n_samples - done)
        q = rng.uniform(chain.lower, chain.upper, (count, chain.dof))
        q[:, -1] = 0.0
        flanges = base @ chain.forward(q)
        if axial:
            frames = flanges @ mount
            voxel, inside, direction, _ = _cells(frames, lower, spec.voxel_size, shape_array,
                                                 directions, spec.n_rolls)
            v, d = voxel[inside], direction[inside]
            x_axis, y_axis = frames[inside, :3, 0], frames[inside, :3, 1]
        for angle, rotation in zip(sweep, last_rotations, strict=True):
            if axial:
                turned_x = np.cos(sign * angle) * x_axis + np.sin(sign * angle) * y_axis
                r = _roll_cells(turned_x, d, directions, spec.n_rolls)
            else:
                turned = flanges.copy()
                turned[:, :3, :3] = flanges[:, :3, :3] @ rotation
                voxel, inside, direction, roll = _cells(turned @ mount, lower, spec.voxel_size,
                                                        shape_array, directions, spec.n_rolls)
                v, d, r = voxel[inside], direction[inside], roll[inside]
            if not len(v):
                continue
            reached[v[:, 0], v[:, 1], v[:, 2], d, r] = True
            q_hit = q[inside].copy()
            q_hit[:, -1] = angle
            witness[v[:, 0], v[:, 1], v[:, 2], d] = q_hit.astype(np.float16)
        done += count
        if progress is not None:
            progress(done, spec.n_samples)
    return CapabilityMap(lower=lower, voxel_size=spec.voxel_size, reached=reached,
                         witness=witness, key=key, build_seconds=time.perf_counter() - start)
