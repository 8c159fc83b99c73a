"""Plots of a capability map: horizontal slices of its voxel index, and their figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspbo.sim.arm.capability_map import CapabilityMap, CapabilityMapError

#: One slice of :func:`index_slices`: centre height, index (ny, nx) and imshow extent.
IndexSlice = tuple[float, np.ndarray, tuple[float, float, float, float]]


def index_slices(capability_map: CapabilityMap, heights: list[float] | tuple[float, ...]
                 ) -> list[IndexSlice]:
    """Horizontal slices of the voxel index for plotting.

    Parameters
    ----------
    capability_map : CapabilityMap
    heights : sequence of float
        World z of each slice, metres; each picks the voxel layer containing it.

    Returns
    -------
    list of (z, index, extent)
        ``z`` is the layer's centre height, ``index`` an array (ny, nx) (rows along y, for
        ``imshow`` with ``origin="lower"``) and ``extent`` = (x_min, x_max, y_min, y_max).

    Raises
    ------
    CapabilityMapError
        If a height lies outside the mapped volume.
    """
    lower, upper, size = capability_map.lower, capability_map.upper, capability_map.voxel_size
    extent = (float(lower[0]), float(upper[0]), float(lower[1]), float(upper[1]))
    index = capability_map.voxel_index
    slices = []
    for height in heights:
        if not lower[2] <= height < upper[2]:
            raise CapabilityMapError(
                f"slice height {height} m is outside the map's z range "
                f"[{lower[2]:.3f}, {upper[2]:.3f})"
            )
        layer = int((height - lower[2]) // size)
        slices.append((float(lower[2] + size * (layer + 0.5)), index[:, :, layer].T, extent))
    return slices


def render_slices(slices: list[IndexSlice], base: np.ndarray, output: Path) -> None:
    """Write a PNG of index slices side by side, the arm's base marked on each.

    Parameters
    ----------
    slices : list of IndexSlice
        From :func:`index_slices`.
    base : ndarray, shape (3,)
        World position of the arm's base, metres.
    output : Path
        PNG file to write (its directory is created).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(1, len(slices), figsize=(4.2 * len(slices), 3.6),
                                layout="constrained", squeeze=False)
    image = None
    for axis, (z, index, extent) in zip(axes[0], slices, strict=True):
        image = axis.imshow(index, origin="lower", extent=extent, vmin=0.0, vmax=1.0,
                            cmap="viridis")
        axis.plot(base[0], base[1], "r^", label="arm base")
        axis.set_title(f"z = {z:.3f} m")
        axis.set_xlabel("x [m]")
        axis.set_ylabel("y [m]")
    if image is None:
        raise ValueError("render_slices needs at least one slice")
    figure.colorbar(image, ax=axes[0].tolist(), label="reachability index")
    output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(output, dpi=100)
    plt.close(figure)
