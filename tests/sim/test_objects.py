"""Object catalogue: pybullet_data objects, both YCB layouts, V-HACD compounds, approximations."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from graspbo.sim.objects import ObjectNotFoundError
from graspbo.sim.objects.catalogue import catalogue_names, load_object
from graspbo.sim.objects.meshes import obj_group_count, solid_problem, stl_to_obj

YCB_NAMES = ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "power_drill_lying",
             "lego_duplo")


@pytest.fixture()
def client():
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _extent(client: int, body: int) -> np.ndarray:
    lower, upper = p.getAABB(body, -1, physicsClientId=client)
    return np.array(upper) - np.array(lower)


def test_catalogue_lists_pybullet_data_and_ycb_names() -> None:
    assert set(catalogue_names()) == {"mug", "lego", *YCB_NAMES}


@pytest.mark.parametrize("name", ["mug", "lego"])
def test_pybullet_data_objects_load_without_download(client: int, name: str) -> None:
    model = load_object(name)
    assert model.source == "pybullet_data" and not model.approximation
    body = model.load(client, (0, 0, 0), (0, 0, 0, 1))
    assert np.all(_extent(client, body) > 0.02)


@pytest.mark.parametrize(
    ("name", "size"),
    [("chips_can", (0.0748, 0.0748, 0.2416)), ("lego_duplo", (0.0634, 0.0318, 0.0238)),
     ("ycb_mug", (0.12, 0.08, 0.081)), ("mustard_bottle", (0.094, 0.06, 0.19)),
     ("power_drill", (0.18, 0.053, 0.182)), ("power_drill_lying", (0.18, 0.19, 0.053))],
)
def test_ycb_names_without_directory_fall_back_to_labelled_approximations(
        client: int, monkeypatch: pytest.MonkeyPatch, name: str, size: tuple) -> None:
    monkeypatch.delenv("GRASPBO_YCB_DIR", raising=False)
    model = load_object(name)
    assert model.approximation and "approximation" in model.label
    body = model.load(client, (0, 0, 0), (0, 0, 0, 1))
    # AABBs carry a few millimetres of collision margin.
    np.testing.assert_allclose(_extent(client, body), size, atol=0.012)


def _ray_depth_into_cavity(client: int, body: int) -> float:
    """Depth below the top at which a vertical ray through the mug's body centre hits it."""
    lower, upper = p.getAABB(body, -1, physicsClientId=client)
    # The handle is on +x (the body is the part of the box away from it).
    x = lower[0] + 0.045
    y = (lower[1] + upper[1]) / 2
    hit = p.rayTest([x, y, upper[2] + 0.05], [x, y, lower[2] - 0.05], physicsClientId=client)[0]
    assert hit[0] == body
    return upper[2] - hit[3][2]


def test_stl_collision_mesh_becomes_a_compound_keeping_the_mug_cavity(
        client: int, ycb_dir: Path) -> None:
    model = load_object("ycb_mug", ycb_dir=ycb_dir)
    assert not model.approximation
    compound = model.load(client, (0, 0, 0), (0, 0, 0, 1))
    hull = p.loadURDF(str(ycb_dir / "mug" / "mug.urdf"), [0.5, 0, 0], physicsClientId=client)
    # The single STL hull caps the cavity; the compound lets the ray reach the inner floor.
    assert _ray_depth_into_cavity(client, hull) < 0.01
    assert _ray_depth_into_cavity(client, compound) > 0.05


def test_eleramp_layout_with_missing_visual_mesh_loads(client: int, ycb_dir: Path,
                                                       tmp_path: Path) -> None:
    folder = tmp_path / "YcbChipsCan"
    folder.mkdir()
    for name in ("model.urdf", "collision_vhacd.obj", "collision_vhacd.mtl"):
        shutil.copy(ycb_dir / "chips_can" / name, folder / name)
    # Upstream model.urdf names a textured.obj that is not there; PyBullet alone refuses it.
    with pytest.raises(p.error):
        p.loadURDF(str(folder / "model.urdf"), physicsClientId=client)
    model = load_object("chips_can", ycb_dir=tmp_path)
    body = model.load(client, (0, 0, 0), (0, 0, 0, 1))
    np.testing.assert_allclose(_extent(client, body), (0.0748, 0.0748, 0.2416), atol=0.012)


def test_stl_reader_merges_shared_vertices(ycb_dir: Path) -> None:
    stl = ycb_dir / "mug" / "025_mug" / "google_16k" / "textured_vhacd.stl"
    text = stl_to_obj(stl)
    vertices = [line for line in text.splitlines() if line.startswith("v ")]
    faces = [line for line in text.splitlines() if line.startswith("f ")]
    triangles = (stl.stat().st_size - 84) // 50
    assert len(faces) <= triangles
    assert len(faces) > 0.95 * triangles
    # A closed triangle mesh has about half as many vertices as triangles (Euler).
    assert 0.4 * triangles < len(vertices) < 0.6 * triangles


def test_bare_mesh_path_gets_a_cached_decomposition(client: int, ycb_dir: Path) -> None:
    stl = ycb_dir / "lego_duplo" / "073-a_lego_duplo" / "google_16k" / "textured_vhacd.stl"
    first = load_object(stl, mass=0.05)
    second = load_object(stl, mass=0.05)
    assert first.urdf == second.urdf
    collision = first.urdf.read_text().split("<collision>")[1].split('filename="')[1].split('"')[0]
    assert obj_group_count(Path(collision)) >= 1
    body = first.load(client, (0, 0, 0), (0, 0, 0, 1))
    assert p.getDynamicsInfo(body, -1, physicsClientId=client)[0] == pytest.approx(0.05)
    np.testing.assert_allclose(sorted(_extent(client, body)), sorted((0.0634, 0.0323, 0.0238)),
                               atol=0.012)


def test_unknown_names_and_missing_files_raise_actionable_errors(tmp_path: Path) -> None:
    with pytest.raises(ObjectNotFoundError, match="chips_can"):
        load_object("teapot")
    with pytest.raises(ObjectNotFoundError, match="does not exist"):
        load_object(tmp_path / "missing.urdf")
    with pytest.raises(ObjectNotFoundError, match="not found"):
        load_object("power_drill", ycb_dir=tmp_path)


TETRAHEDRON = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def test_a_mesh_that_encloses_a_volume_passes_the_solid_check() -> None:
    assert solid_problem(TETRAHEDRON) is None
    # texture and normal references, negative (relative) numbers, a line written as a face
    relative = TETRAHEDRON.replace("f 1 3 2", "f -4/1/1 -2/2/2 -3/3/3") + "f 1 2\n"
    assert solid_problem(relative) is None


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        (TETRAHEDRON.replace("v 0 0 0.05", "v 0.05 0.05 0"), "flat"),  # four corners, one plane
        ("v 0 0 0\nv 0.01 0.01 0.01\nv 0.02 0.02 0.02\nv 0.04 0.04 0.04\nf 1 2 3\nf 2 3 4\n",
         "flat"),  # four on one line
        (TETRAHEDRON.replace("v 0.05 0 0", "v nan 0 0"), "not three finite numbers"),
        (TETRAHEDRON.replace("v 0.05 0 0", "v 0.05 0"), "not three finite numbers"),
        (TETRAHEDRON + "f 1 2 9\n", "vertex 9 of its 4"),
        (TETRAHEDRON + "f 0 1 2\n", "does not have"),
        (TETRAHEDRON.replace("f 1 3 2", "f -5 1 2"), "does not have"),
        (TETRAHEDRON.replace("f 1 3 2", "f a b c"), "not vertex numbers"),
        ("\n".join(line for line in TETRAHEDRON.splitlines() if line[0] == "v"), "0 faces"),
    ],
    ids=["plane", "line", "nan", "two-coordinates", "past-the-end", "zero", "before-the-first",
         "words", "no-face"],
)
def test_a_mesh_that_cannot_enclose_a_volume_is_named(text: str, reason: str) -> None:
    problem = solid_problem(text)
    assert problem is not None and reason in problem


@pytest.mark.timeout(60)
def test_a_flat_bare_mesh_is_refused_before_the_decomposition(tmp_path: Path) -> None:
    # V-HACD did not return on such meshes (a square sheet, a face past the last vertex)
    sheet = tmp_path / "sheet.obj"
    sheet.write_text("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0.05 0.05 0\nf 1 2 3\nf 2 4 3\n")
    with pytest.raises(ObjectNotFoundError, match=r"sheet\.obj is flat"):
        load_object(sheet)
    broken = tmp_path / "broken.obj"
    broken.write_text(TETRAHEDRON + "f 1 2 9\n")
    with pytest.raises(ObjectNotFoundError, match=r"broken\.obj has a face on vertex 9"):
        load_object(broken)
