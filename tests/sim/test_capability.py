"""The capability map: its cells against direct IK, its persistence and cache."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.arm.capability_cache import capability_map_for, load_map, map_path, save_map
from graspbo.sim.arm.capability_map import (
    CapabilityMap,
    CapabilityMapError,
    CapabilitySpec,
    fibonacci_directions,
)
from graspbo.sim.arm.robot import Arm, ArmSpec
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.world import TableSpec
from graspbo.transforms import quaternion_to_matrix, transform

TABLE = TableSpec()
PALM = HandSpec().palm_size[2]


@pytest.fixture(scope="module")
def coarse_map() -> CapabilityMap:
    return capability_map_for(ArmSpec(), TABLE, PALM, CapabilitySpec.coarse())


@pytest.fixture(scope="module")
def arm() -> Iterator[Arm]:
    client = p.connect(p.DIRECT)
    try:
        yield Arm(client, ArmSpec(), TABLE, PALM)
    finally:
        p.disconnect(client)


def test_directions_are_unit_and_spread_evenly() -> None:
    directions = fibonacci_directions(64)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0)
    assert np.linalg.norm(directions.mean(axis=0)) < 0.02  # balanced over the sphere
    cosines = directions @ directions.T - 2.0 * np.eye(64)
    nearest = np.degrees(np.arccos(cosines.max(axis=1)))
    # an even spread of 64 points leaves every point's nearest neighbour 20-35 degrees away
    assert nearest.min() > 15.0 and nearest.max() < 35.0


@pytest.mark.slow
def test_map_covers_the_volume_over_the_table(coarse_map: CapabilityMap) -> None:
    lower, upper = coarse_map.lower, coarse_map.upper
    assert lower[0] <= -0.75 and upper[0] >= 0.75 and lower[1] <= -0.5 and upper[1] >= 0.5
    assert lower[2] < 0.0 < 0.6 <= upper[2]
    index = coarse_map.voxel_index
    assert index.min() >= 0.0 and index.max() <= 1.0
    assert index.max() > 0.8  # in front of the arm almost every orientation is reachable
    assert coarse_map.index(np.array([0.0, -2.0, 0.3])) == 0.0


@pytest.mark.slow
def test_fresh_fk_samples_land_in_reached_cells(coarse_map: CapabilityMap, arm: Arm) -> None:
    rng = np.random.default_rng(123)  # not the build seed
    frames = arm.palm_frames(rng.uniform(arm.lower, arm.upper, (20000, arm.chain.dof)))
    voxel, inside, direction, roll = coarse_map.cells(frames)
    hit = coarse_map.reached[voxel[inside, 0], voxel[inside, 1], voxel[inside, 2],
                             direction[inside], roll[inside]]
    assert inside.sum() > 1000
    assert hit.mean() > 0.97


@pytest.mark.slow
def test_index_agrees_with_direct_ik_on_random_poses(coarse_map: CapabilityMap, arm: Arm
                                                     ) -> None:
    rng = np.random.default_rng(2024)
    agree, reachable = 0, 0
    for _ in range(50):
        rotation = quaternion_to_matrix(rng.normal(size=4))
        frame = transform(rotation, rng.uniform(coarse_map.lower, coarse_map.upper))
        predicted = coarse_map.pose_index(frame) >= 0.5
        solved = arm.solve_ik(frame) is not None  # seeds of its own, no map witness
        agree += predicted == solved
        reachable += solved
    assert 10 <= reachable <= 40  # the poses mix reachable and unreachable ones
    assert agree >= 45


@pytest.mark.slow
def test_witness_reaches_its_cell(coarse_map: CapabilityMap, arm: Arm) -> None:
    rng = np.random.default_rng(7)
    frames = arm.palm_frames(rng.uniform(arm.lower, arm.upper, (400, arm.chain.dof)))
    checked = 0
    for frame in frames:
        q = coarse_map.witness_for(frame)
        if q is None:
            continue
        checked += 1
        reached = arm.palm_frames(q[None])[0]
        voxel, _, direction, _ = coarse_map.cells(frame[None])
        centre = coarse_map.lower + coarse_map.voxel_size * (voxel[0] + 0.5)
        # float16 storage may move the witness a few millimetres, across a voxel face at most
        half_diagonal = coarse_map.voxel_size * math.sqrt(3.0) / 2.0
        assert np.linalg.norm(reached[:3, 3] - centre) < half_diagonal + 0.01
        axis = coarse_map.directions[direction[0]]
        assert np.degrees(np.arccos(np.clip(reached[:3, 2] @ axis, -1, 1))) < 45.0
    assert checked > 20


@pytest.mark.slow
def test_save_and_load_round_trip(coarse_map: CapabilityMap, tmp_path: Path) -> None:
    path = save_map(coarse_map, tmp_path / "map.npz")
    loaded = load_map(path)
    np.testing.assert_array_equal(loaded.reached, coarse_map.reached)
    np.testing.assert_array_equal(loaded.witness, coarse_map.witness)
    np.testing.assert_array_equal(loaded.lower, coarse_map.lower)
    assert loaded.key == coarse_map.key and loaded.voxel_size == coarse_map.voxel_size


def test_cache_is_keyed_by_the_mount(tmp_path: Path) -> None:
    spec = CapabilitySpec(voxel_size=0.1, n_directions=8, n_rolls=2, n_samples=20000)
    built = capability_map_for(ArmSpec(), TABLE, PALM, spec, directory=tmp_path)
    assert map_path(built.key, tmp_path).exists()
    again = capability_map_for(ArmSpec(), TABLE, PALM, spec, directory=tmp_path)
    assert again.key == built.key and again.build_seconds == built.build_seconds  # loaded
    moved = capability_map_for(ArmSpec(mount_xy=(0.2, -0.68)), TABLE, PALM, spec,
                               directory=tmp_path)
    assert moved.key != built.key
    assert not np.array_equal(moved.reached, built.reached)


def test_unreadable_map_file_is_reported(tmp_path: Path) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a map")
    with pytest.raises(CapabilityMapError, match="cannot read"):
        load_map(bad)


def test_spec_validation() -> None:
    with pytest.raises(CapabilityMapError, match="voxel_size"):
        CapabilitySpec(voxel_size=0.0)
    with pytest.raises(CapabilityMapError, match="n_rolls"):
        CapabilitySpec(n_rolls=0)
    assert math.isclose(CapabilitySpec.coarse().voxel_size, 0.05)
