"""Issue 32, defect 13: ``graspbo demo`` fetches the paper's YCB meshes when the network allows
(from the loopback mirror here: no test reaches the network), once, and says in one line when it
cannot, grasping the built-in approximation then.

The demo's optimization is replaced by a record of what it would grasp (the source of its
object's geometry); ``tests/cli/test_demo_cli.py`` runs it whole.
"""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.cli.demo import FETCH_TIMEOUT
from graspbo.sim.objects.catalogue import load_object
from graspbo.ycb import OBJECTS, object_status

PAPER = ("chips_can", "mustard_bottle", "ycb_mug", "power_drill", "lego_duplo")


@pytest.fixture
def grasped(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Where the geometry of each object the demo starts to optimize comes from; the demo ends
    there."""
    sources: list[str] = []

    def run(config, *args, **kwargs):
        sources.append(load_object(config.object, ycb_dir=config.ycb_dir).source)
        raise typer.Exit(0)

    monkeypatch.setattr("graspbo.cli.demo.run_and_summarize", run)
    return sources


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A cache of this test's own (the fetched meshes go to its ``ycb/``), no YCB directory."""
    monkeypatch.setenv("GRASPBO_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("GRASPBO_YCB_DIR", raising=False)
    return tmp_path / "cache"


def demo(tmp_path: Path):
    result = CliRunner().invoke(app, ["demo", "--init", "1", "--iterations", "0",
                                      "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    return result


def error_lines(result) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.strip()]


def test_the_demo_fetches_the_paper_meshes_once_and_grasps_the_real_one(mirror, cache,
                                                                          grasped, tmp_path):
    first = demo(tmp_path)
    assert error_lines(first) == []
    fetch_lines = [line.split(":")[0].strip() for line in first.stdout.splitlines()
                   if line.endswith(")") and " files fetched and verified (" in line]
    assert fetch_lines == ["mustard_bottle", "chips_can", "ycb_mug", "power_drill", "lego_duplo"]
    for name in PAPER:
        assert object_status(OBJECTS[name], cache / "ycb").state == "verified"
    assert "licence: meshes: " in first.stdout and "cite: B. Calli" in first.stdout
    fetched = [path for path, _ in mirror.requests if "/ycb/" in path or "ycb_objects" in path]
    assert "mustard_bottle" in fetched[0]  # the demo's object first
    assert grasped == [str(cache / "ycb" / "mustard_bottle" / "mustard_bottle.urdf")]

    mirror.requests.clear()
    again = demo(tmp_path)
    assert mirror.requests == []  # once
    assert "fetched" not in again.stdout and error_lines(again) == []
    assert grasped[1] == grasped[0]


def closed_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_without_network_the_demo_says_so_in_one_line_and_grasps_the_approximation(
        cache, grasped, tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBO_YCB_MIRROR", f"http://127.0.0.1:{closed_port()}")
    result = demo(tmp_path)
    [line] = error_lines(result)
    assert line.startswith("cannot fetch the YCB meshes (cannot reach http://127.0.0.1:")
    assert line.endswith("): using the built-in approximation of mustard_bottle; "
                         "`graspbo ycb fetch` gets the real mesh")
    assert grasped == ["built-in approximation"]
    assert not (cache / "ycb").exists()


def test_a_silent_network_is_given_up_within_seconds(cache, grasped, tmp_path, monkeypatch):
    with socket.socket() as silent:  # accepts connections (the backlog), never answers
        silent.bind(("127.0.0.1", 0))
        silent.listen()
        monkeypatch.setenv("GRASPBO_YCB_MIRROR", f"http://127.0.0.1:{silent.getsockname()[1]}")
        started = time.perf_counter()
        result = demo(tmp_path)
        waited = time.perf_counter() - started
    assert FETCH_TIMEOUT <= 5.0
    assert waited < FETCH_TIMEOUT + 3.0
    [line] = error_lines(result)
    assert "timed out" in line and "built-in approximation of mustard_bottle" in line
    assert grasped == ["built-in approximation"]


def test_when_only_the_demo_object_arrives_it_is_grasped_and_the_line_says_so(
        mirror, cache, grasped, tmp_path):
    mirror.corrupt.add("collision_vhacd.obj")  # the chips can's (fetched after the bottle)
    result = demo(tmp_path)
    [line] = error_lines(result)
    assert "checksum mismatch" in line
    assert line.endswith("mustard_bottle is fetched; `graspbo ycb fetch` gets the others")
    assert grasped == [str(cache / "ycb" / "mustard_bottle" / "mustard_bottle.urdf")]


def test_a_ycb_directory_of_ones_own_is_used_without_a_fetch(mirror, cache, grasped, ycb_dir,
                                                             tmp_path, monkeypatch):
    monkeypatch.setenv("GRASPBO_YCB_DIR", str(ycb_dir))
    result = demo(tmp_path)
    assert mirror.requests == [] and error_lines(result) == []
    assert grasped == [str(ycb_dir / "mustard_bottle" / "mustard_bottle.urdf")]


@pytest.mark.slow
def test_the_whole_demo_grasps_the_fetched_mustard_bottle(mirror, cache, tmp_path):
    result = CliRunner().invoke(app, ["demo", "--init", "2", "--iterations", "0",
                                      "--out", str(tmp_path / "out")], env={"COLUMNS": "400"})
    assert result.exit_code == 0, result.output
    urdf = cache / "ycb" / "mustard_bottle" / "mustard_bottle.urdf"
    assert any(line.startswith("│ object") and str(urdf) in line
               for line in result.stdout.splitlines()), result.stdout
    assert "approximation" not in result.output
