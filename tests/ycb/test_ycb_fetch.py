"""``graspbo ycb fetch|list`` against a loopback mirror of the reference copy of the set."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.sim.objects.catalogue import load_object
from graspbo.ycb import OBJECTS, default_ycb_dir
from graspbo.ycb.fetch import ATTEMPTS, STAGING


def ycb(*args: str):
    return CliRunner().invoke(app, ["ycb", *args])


def snapshot(root: Path) -> dict[str, str]:
    """Every file under ``root`` (hidden ones too) with its sha256."""
    return {str(path.relative_to(root)): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(root.rglob("*")) if path.is_file()}


def tree(root: Path) -> list[str]:
    """Every file and folder under ``root`` (hidden ones too)."""
    return sorted(str(path.relative_to(root)) for path in root.rglob("*"))


def listing(*args: str) -> dict[str, tuple[str, str]]:
    """``graspbo ycb list``: object name -> (state, "verified/files")."""
    result = ycb("list", *args)
    assert result.exit_code == 0, result.output
    rows = [line.split() for line in result.stdout.splitlines()[1:]]
    return {row[0]: (row[2], row[3]) for row in rows}


def one_error_line(result) -> str:
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


def test_manifest_hashes_are_those_of_the_reference_copy(ycb_dir):
    listed = {}
    for obj in OBJECTS.values():
        for file in (*obj.source.notices, *obj.files):
            listed[file.path] = file
    for path, file in listed.items():
        data = (ycb_dir / path).read_bytes()
        assert (hashlib.sha256(data).hexdigest(), len(data)) == (file.sha256, file.size), path
    reference = {p for p in snapshot(ycb_dir) if p != "SOURCE.md"}
    assert set(listed) == reference
    assert [name for name, obj in OBJECTS.items() if obj.paper] == [
        "chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo"]
    assert OBJECTS["power_drill"].folder == "power_drill_upright"
    assert OBJECTS["power_drill_lying"].folder == "power_drill"


def test_fetch_all_stores_the_reference_copy_and_the_catalogue_finds_it(mirror, ycb_dir,
                                                                         tmp_path):
    dest = tmp_path / "ycb"
    result = ycb("fetch", "--all", "--dest", str(dest))
    assert result.exit_code == 0, result.output
    reference = snapshot(ycb_dir)
    del reference["SOURCE.md"]
    assert snapshot(dest) == reference
    assert "licence: chips_can, power_drill: files of eleramp/pybullet-object-models@57cc400, " \
           "LGPL-2.1" in result.stdout
    assert "CC BY 4.0" in result.stdout
    assert "cite: B. Calli" in result.stdout
    for name in ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo"):
        model = load_object(name, ycb_dir=dest)
        assert not model.approximation
        assert Path(model.source).is_relative_to(dest), model.source

    assert listing("--dest", str(dest)) == {
        name: ("verified", f"{len(obj.files)}/{len(obj.files)}") for name, obj in OBJECTS.items()}

    mirror.requests.clear()
    again = ycb("fetch", "--all", "--dest", str(dest))
    assert again.exit_code == 0, again.output
    assert again.stdout.count("already present, verified") == len(OBJECTS)
    assert mirror.requests == []


def test_fetch_into_the_cache_is_the_default_ycb_dir(mirror, tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBO_CACHE_DIR", str(tmp_path / "cache"))
    assert default_ycb_dir() is None
    result = ycb("fetch", "mustard_bottle")
    assert result.exit_code == 0, result.output
    assert default_ycb_dir() == tmp_path / "cache" / "ycb"
    model = load_object("mustard_bottle", ycb_dir=default_ycb_dir())
    assert model.source == str(tmp_path / "cache" / "ycb" / "mustard_bottle" /
                               "mustard_bottle.urdf")
    listed = ycb("list")
    assert f"YCB directory: {tmp_path / 'cache' / 'ycb'}" in listed.stdout
    assert listing()["mustard_bottle"] == ("verified", "5/5")
    assert listing()["ycb_mug"] == ("missing", "0/5")


def test_a_cut_off_transfer_is_resumed_with_a_range_request(mirror, ycb_dir, tmp_path):
    mirror.cuts["textured.obj"] = 1
    result = ycb("fetch", "mustard_bottle", "--dest", str(tmp_path))
    assert result.exit_code == 0, result.output
    size = (ycb_dir / "mustard_bottle/006_mustard_bottle/google_16k/textured.obj").stat().st_size
    ranges = [r for path, r in mirror.requests if path.endswith("/textured.obj")]
    assert ranges == [None, f"bytes={size // 2}-"]
    assert listing("--dest", str(tmp_path))["mustard_bottle"] == ("verified", "5/5")
    assert not (tmp_path / STAGING).exists()


def test_a_transfer_cut_off_every_time_fails_and_the_next_fetch_resumes_it(mirror, tmp_path):
    mirror.cuts["textured.obj"] = ATTEMPTS
    line = one_error_line(ycb("fetch", "mustard_bottle", "--dest", str(tmp_path)))
    assert "cut off" in line and "again to resume" in line
    left = snapshot(tmp_path)
    assert [Path(p).parent.name for p in left] == [STAGING]  # only the bytes received
    assert [Path(p).suffix for p in left] == [".part"]
    part_size = (tmp_path / next(iter(left))).stat().st_size

    mirror.requests.clear()
    result = ycb("fetch", "mustard_bottle", "--dest", str(tmp_path))
    assert result.exit_code == 0, result.output
    assert (next(p for p in mirror.requests if p[0].endswith("/textured.obj"))[1]
            == f"bytes={part_size}-")
    assert not (tmp_path / STAGING).exists()
    assert listing("--dest", str(tmp_path))["mustard_bottle"] == ("verified", "5/5")


def test_a_corrupted_download_is_refused_and_the_cache_left_as_it_was(mirror, tmp_path):
    assert ycb("fetch", "lego_duplo", "--dest", str(tmp_path)).exit_code == 0
    before = snapshot(tmp_path)
    mirror.corrupt.add("texture_map.jpg")
    line = one_error_line(ycb("fetch", "mustard_bottle", "--dest", str(tmp_path)))
    assert "checksum mismatch" in line and "texture_map.jpg" in line
    assert snapshot(tmp_path) == before


def test_derived_files_are_made_from_their_upstream_blob(mirror, ycb_dir, tmp_path):
    # The mirror serves the chips can's upstream model.urdf; the upright drill's material file
    # upstream names a texture the source lacks, which the stored copy goes without.
    mirror.append["textured_simple_reoriented.mtl"] = b"map_Kd texture_map.png\n"
    result = ycb("fetch", "chips_can", "power_drill", "--dest", str(tmp_path))
    assert result.exit_code == 0, result.output
    for path in ("chips_can/model_vhacd_visual.urdf",
                 "power_drill_upright/textured_simple_reoriented.mtl"):
        assert (tmp_path / path).read_bytes() == (ycb_dir / path).read_bytes()
    served = {p.rsplit("/", 1)[-1] for p, _ in mirror.requests}
    assert "model_vhacd_visual.urdf" not in served


def test_a_modified_file_is_listed_and_fetch_replaces_it(mirror, tmp_path):
    assert ycb("fetch", "ycb_mug", "--dest", str(tmp_path)).exit_code == 0
    mtl = tmp_path / "mug/025_mug/google_16k/textured.mtl"
    mtl.write_text("newmtl edited\n")
    assert listing("--dest", str(tmp_path))["ycb_mug"] == ("modified", "4/5")
    assert "(differs: mug/025_mug/google_16k/textured.mtl)" in ycb("list", "--dest",
                                                                   str(tmp_path)).stdout
    result = ycb("fetch", "ycb_mug", "--dest", str(tmp_path))
    assert "ycb_mug: 1 files fetched and verified" in result.stdout
    assert listing("--dest", str(tmp_path))["ycb_mug"] == ("verified", "5/5")


def test_not_found_on_the_mirror(mirror, tmp_path):
    line = one_error_line(ycb("fetch", "chips_can", "--dest", str(tmp_path / "ycb"),
                              "--mirror", f"{mirror.url}/no-such-mirror"))
    assert "HTTP 404" in line
    assert tree(tmp_path) == []  # not even an empty ycb/


def closed_port() -> int:
    """A port on 127.0.0.1 nothing listens on."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_no_network(tmp_path):
    line = one_error_line(ycb("fetch", "--dest", str(tmp_path / "new" / "ycb"),
                              "--mirror", f"http://127.0.0.1:{closed_port()}"))
    assert "cannot reach" in line and "refused" in line
    assert tree(tmp_path) == []  # the folders it made are gone: no new/, no ycb/


def test_no_network_into_the_cache_leaves_no_ycb_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBO_CACHE_DIR", str(tmp_path / "cache"))
    one_error_line(ycb("fetch", "mustard_bottle", "--mirror",
                       f"http://127.0.0.1:{closed_port()}"))
    assert not (tmp_path / "cache" / "ycb").exists()
    assert default_ycb_dir() is None


def test_a_failure_after_a_fetched_object_keeps_the_folder_and_removes_only_its_own(mirror,
                                                                                     tmp_path):
    dest = tmp_path / "ycb"
    assert ycb("fetch", "lego_duplo", "--dest", str(dest)).exit_code == 0
    before = tree(dest)
    mirror.corrupt.add("texture_map.jpg")
    one_error_line(ycb("fetch", "mustard_bottle", "--dest", str(dest)))
    assert tree(dest) == before  # no mustard_bottle/ folder, no .partial/


def test_a_cut_off_transfer_into_a_new_folder_keeps_only_what_the_resume_needs(mirror,
                                                                               tmp_path):
    dest = tmp_path / "new" / "ycb"
    mirror.cuts["textured.obj"] = ATTEMPTS
    assert "cut off" in one_error_line(ycb("fetch", "mustard_bottle", "--dest", str(dest)))
    part = "new/ycb/.partial/mustard_bottle__006_mustard_bottle__google_16k__textured.obj.part"
    assert tree(tmp_path) == ["new", "new/ycb", "new/ycb/.partial", part]
    result = ycb("fetch", "mustard_bottle", "--dest", str(dest))
    assert result.exit_code == 0, result.output
    assert STAGING not in tree(dest)


@pytest.mark.parametrize(("mount", "message"), [
    ('mount --bind -o ro "$0" "$0"', "Read-only file system"),
    ('mount -t tmpfs -o size=1m tmpfs "$0"', "No space left on device"),
])
def test_unwritable_destination(mirror, tmp_path, mount, message):
    """As root, a private mount namespace makes the destination a read-only or a full file
    system; the files left in it are listed from inside before the namespace goes."""
    dest = tmp_path / "ycb"
    dest.mkdir()
    fetch = [sys.executable, "-m", "graspbo", "ycb", "fetch", "mustard_bottle", "--dest",
             str(dest)]
    if os.geteuid() == 0 and shutil.which("unshare"):
        command = ["unshare", "-m", "sh", "-c",
                   f'{mount} && "$@"; code=$?; find "$0" -type f -printf "left: %p\\n"; exit $code',
                   str(dest), *fetch]
    elif "--bind" in mount:
        dest.chmod(0o555)
        command = fetch
    else:
        pytest.skip("a full file system needs root and unshare")
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    dest.chmod(0o755)
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0] == f"graspbo: error: cannot write to {dest}: {message}"
    assert "left: " not in result.stdout  # no file left inside the mount
    assert snapshot(dest) == {}


@pytest.mark.parametrize(("args", "message"), [
    (["no_such_object"], "unknown YCB object 'no_such_object': give one of chips_can"),
    (["mug"], "unknown YCB object 'mug' (did you mean 'ycb_mug'?): give one of"),
    (["mustard"], "unknown YCB object 'mustard' (did you mean 'mustard_bottle'?)"),
    (["chips_can", "--all"], "not both"),
])
def test_bad_input(tmp_path, args, message):
    assert message in one_error_line(ycb("fetch", *args, "--dest", str(tmp_path)))
    assert snapshot(tmp_path) == {}


@pytest.mark.slow
def test_after_fetch_optimize_grasps_the_mesh_without_a_flag(mirror, tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBO_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("GRASPBO_YCB_DIR", raising=False)
    assert ycb("fetch", "mustard_bottle").exit_code == 0
    command = [sys.executable, "-m", "graspbo", "optimize", "mustard_bottle", "--mode", "free",
               "--init", "2", "--iterations", "0", "--no-lift", "--format", "json", "-q",
               "--store", str(tmp_path / "runs.db")]
    done = subprocess.run(command, capture_output=True, text=True, check=False,
                          env={**os.environ, "GRASPBO_CACHE_DIR": str(tmp_path / "cache")})
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["object_source"] == str(tmp_path / "cache" / "ycb" / "mustard_bottle" /
                                           "mustard_bottle.urdf")
