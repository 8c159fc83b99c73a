"""``graspbo capability-map build|show`` and the slice data behind the picture."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.sim.arm.capability_cache import capability_map_for
from graspbo.sim.arm.capability_map import CapabilityMapError, CapabilitySpec
from graspbo.sim.arm.capability_plot import index_slices
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.world import TableSpec

SMALL = ["--voxel", "0.1", "--directions", "8", "--rolls", "2", "--samples", "50000"]


def test_build_then_show_writes_a_png(tmp_path: Path) -> None:
    runner = CliRunner()
    cache = ["--cache-dir", str(tmp_path)]
    built = runner.invoke(app, ["capability-map", "build", *SMALL, *cache, "--format", "json"])
    assert built.exit_code == 0, built.output
    summary = json.loads(built.stdout)
    assert Path(summary["path"]).exists() and 0.0 < summary["mean_index"] < 1.0
    png = tmp_path / "map.png"
    shown = runner.invoke(app, ["capability-map", "show", *SMALL, *cache, "-o", str(png)])
    assert shown.exit_code == 0, shown.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_without_a_built_map_is_a_usage_error(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["capability-map", "show", *SMALL, "--cache-dir",
                                      str(tmp_path), "-o", str(tmp_path / "x.png")])
    assert result.exit_code == 2 and "capability-map build" in result.output


def test_slices_are_the_voxel_index_layers(tmp_path: Path) -> None:
    spec = CapabilitySpec(voxel_size=0.1, n_directions=8, n_rolls=2, n_samples=50000)
    built = capability_map_for(ArmSpec(), TableSpec(), 0.02, spec, directory=tmp_path)
    (z, layer, extent), = index_slices(built, [0.12])
    assert z == pytest.approx(built.lower[2] + 0.1 * 1.5)  # the layer holding z = 0.12
    np.testing.assert_array_equal(layer, built.voxel_index[:, :, 1].T)
    assert extent == (built.lower[0], built.upper[0], built.lower[1], built.upper[1])
    with pytest.raises(CapabilityMapError, match="outside"):
        index_slices(built, [5.0])
