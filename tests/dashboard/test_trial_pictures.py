"""Any trial's picture on demand: rendered by the run's rebuilt simulator, cached on disk."""

from __future__ import annotations

import struct
import threading
from pathlib import Path

import pytest
from fake_runs import write_run
from fastapi.testclient import TestClient
from made_runs import CAMPAIGN, SIM_RUN

import graspbo.world as world_module
from graspbo.dashboard import create_app
from graspbo.store import ReadOnlyRunStore, RunStore, TrialRecord

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _url(run: str, index: int) -> str:
    return f"/runs/{run}/trials/{index}/picture.png"


def _size(png: bytes) -> tuple[int, int]:
    """Width and height from a PNG's IHDR chunk."""
    assert png[:8] == PNG_SIGNATURE and png[12:16] == b"IHDR"
    width, height = struct.unpack(">II", png[16:24])
    return width, height


def _count_builds(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Record every simulator the dashboard builds."""
    built: list[str] = []
    build = world_module.build_world

    def counted(spec):  # type: ignore[no-untyped-def]
        built.append(spec.object.source)
        return build(spec)

    monkeypatch.setattr(world_module, "build_world", counted)
    return built


def test_a_trial_is_rendered_once_then_served_from_the_cache(
    made_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    built = _count_builds(monkeypatch)
    client = TestClient(create_app(made_store, picture_cache=tmp_path))
    first = client.get(_url(SIM_RUN, 1))
    assert first.status_code == 200
    assert first.headers["content-type"] == "image/png"
    assert _size(first.content) == (960, 360)  # two 480 x 360 views side by side
    assert len(first.content) > 5000
    (cached,) = tmp_path.glob("*.png")
    assert cached.read_bytes() == first.content
    assert built == ["chips_can"]
    second = client.get(_url(SIM_RUN, 1))
    assert second.content == first.content
    assert built == ["chips_can"]  # no simulator built for the second request
    other = client.get(_url(SIM_RUN, 0))
    assert other.status_code == 200 and other.content != first.content
    assert len(list(tmp_path.glob("*.png"))) == 2


def test_a_campaign_run_with_slashes_in_its_name_is_pictured(made_store: Path,
                                                             tmp_path: Path) -> None:
    with ReadOnlyRunStore(made_store) as reader:
        run = next(r.name for r in reader.list_runs()
                   if r.name.startswith(f"{CAMPAIGN.name}/") and r.config["kind"] == "optimize")
    reply = TestClient(create_app(made_store, picture_cache=tmp_path)).get(_url(run, 2))
    assert reply.status_code == 200
    assert reply.content[:8] == PNG_SIGNATURE


def test_two_requests_at_once_build_one_simulator(
    made_store: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    built = _count_builds(monkeypatch)
    client = TestClient(create_app(made_store, picture_cache=tmp_path))
    replies: list[bytes] = []
    threads = [threading.Thread(target=lambda: replies.append(client.get(_url(SIM_RUN, 0))
                                                              .content)) for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert len(replies) == 2 and replies[0] == replies[1]
    assert replies[0][:8] == PNG_SIGNATURE
    assert built == ["chips_can"]


def test_no_picture_without_a_simulator_says_why(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    with RunStore(store) as writing:
        write_run(writing, "robot-study", 3, kind="study")
        write_run(writing, "posed", 2)
        posed = writing.trials("posed")[0]
        writing.create_run("lost", {"kind": "optimize", "object": "no_such_object",
                                    "mode": "free"}, seed=0)
        writing.append_trial("lost", posed)
        writing.create_run("odd", {"kind": "optimize", "mode": "sideways"}, seed=0)
        writing.create_run("poseless", {"kind": "optimize", "mode": "free"}, seed=0)
        writing.append_trial("poseless", TrialRecord(index=0, phase="init", x=posed.x, y=0.0))
    client = TestClient(create_app(store, picture_cache=tmp_path / "cache"))
    cases = {
        ("robot-study", 0): "is a study run",
        ("odd", 0): "do not rebuild a simulator: mode must be one of",
        ("posed", 7): "has no trial #7",
        ("poseless", 0): "trial #0 stored no pose",
        ("lost", 0): "cannot build the simulator of 'no_such_object'",
    }
    for (run, index), reason in cases.items():
        reply = client.get(_url(run, index))
        assert reply.status_code == 404
        assert reply.json()["detail"].startswith("no picture: ")
        assert reason in reply.json()["detail"]
    assert "no run named 'missing'" in client.get(_url("missing", 0)).json()["detail"]
    assert not list((tmp_path / "cache").glob("*.png"))


def test_an_unwritable_cache_serves_pictures_uncached(made_store: Path, tmp_path: Path) -> None:
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    client = TestClient(create_app(made_store, picture_cache=blocked))
    reply = client.get(_url(SIM_RUN, 0))
    assert reply.status_code == 200 and reply.content[:8] == PNG_SIGNATURE
    assert blocked.read_text() == "not a folder"
