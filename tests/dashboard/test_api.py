"""The dashboard's JSON endpoints, its mount inside ``graspbo serve`` and its command."""

from __future__ import annotations

import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from fake_runs import write_sample_store
from fastapi.testclient import TestClient

from graspbo.dashboard import create_app, mount, public_paths
from graspbo.store import ReadOnlyRunStore, RunRecord
from graspbo.store.run_files import files_dir

PNG = b"\x89PNG\r\n\x1a\n" + b"\x00" * 16


@pytest.fixture
def store(tmp_path: Path) -> Path:
    path = tmp_path / "runs.db"
    write_sample_store(path)
    return path


def test_runs_lists_kinds_states_best_y_and_campaigns(store: Path) -> None:
    data = TestClient(create_app(store)).get("/api/runs").json()
    runs = {run["name"]: run for run in data["runs"]}
    assert runs["mug-free"]["kind"] == "optimize"
    assert runs["mug-free"]["status"] == "finished"
    assert runs["robot-study"]["kind"] == "study"
    assert runs["robot-study"]["status"] == "running"
    assert runs["camp/mug/eps/r00"]["campaign"] == "camp"
    assert runs["mug-free"]["campaign"] is None
    view = TestClient(create_app(store)).get("/api/run", params={"name": "mug-free"}).json()
    rows = view["trials"]["table"]["rows"]
    assert runs["mug-free"]["best_y"] == max(row[2] for row in rows)
    (campaign,) = data["campaigns"]
    assert campaign["name"] == "camp"
    assert (campaign["n_runs"], campaign["n_finished"], campaign["n_trials"]) == (2, 1, 9)
    assert campaign["best_y"] == max(runs["camp/mug/eps/r00"]["best_y"],
                                     runs["camp/mug/eps/r01"]["best_y"])


def test_run_has_every_component_failure_and_parameter(store: Path) -> None:
    client = TestClient(create_app(store))
    view = client.get("/api/run", params={"name": "mug-free"}).json()["trials"]
    keys = [column["key"] for column in view["table"]["columns"]]
    assert keys[:8] == ["index", "phase", "y", "failure", "x:x", "x:y", "x:z", "x:roll"]
    assert {"c:Q_m", "c:reason", "c:n_c", "t:simulation"} <= set(keys)
    rows = view["table"]["rows"]
    assert len(rows) == 12
    assert rows[1][keys.index("failure")] == "workbench_collision"
    assert rows[1][keys.index("c:reason")] == "workbench_collision"
    assert rows[0][keys.index("phase")] == "init"
    ys = [row[2] for row in rows]
    best_so_far = [max(ys[: i + 1]) for i in range(len(ys))]
    steps = [[i, b] for i, b in enumerate(best_so_far)
             if i in (0, len(ys) - 1) or b != best_so_far[i - 1]]
    assert view["convergence"]["best_so_far"] == steps
    assert len(steps) < len(ys)
    assert view["convergence"]["n_init"] == 5
    assert view["best"]["y"] == max(ys)
    unchanged = client.get("/api/run", params={"name": "mug-free", "known": 12}).json()
    assert unchanged["changed"] is False
    assert "trials" not in unchanged
    assert client.get("/api/run", params={"name": "mug-free", "known": 11}).json()["changed"]
    missing = client.get("/api/run", params={"name": "nope"})
    assert missing.status_code == 404
    assert "nope" in missing.json()["detail"]


def test_picture_from_the_summary_folder_and_nowhere_else(store: Path) -> None:
    client = TestClient(create_app(store))
    assert client.get("/api/run", params={"name": "mug-free"}).json()["picture"] is False
    assert client.get("/api/picture", params={"name": "mug-free"}).status_code == 404
    folder = files_dir(store, "mug-free")
    folder.mkdir(parents=True)
    (folder / "best_grasp.png").write_bytes(PNG)
    assert client.get("/api/run", params={"name": "mug-free"}).json()["picture"] is True
    reply = client.get("/api/picture", params={"name": "mug-free"})
    assert reply.status_code == 200
    assert reply.headers["content-type"] == "image/png"
    assert reply.content == PNG
    assert client.get("/api/picture", params={"name": "../runs"}).status_code == 404


def test_pages_and_vendored_chart_library_are_served(store: Path) -> None:
    client = TestClient(create_app(store))
    for path in ("/", "/run?name=mug-free", "/campaign?name=camp"):
        reply = client.get(path)
        assert reply.status_code == 200
        assert reply.headers["content-type"].startswith("text/html")
    chart = client.get("/static/echarts.min.js")
    assert chart.status_code == 200
    assert len(chart.content) > 500_000
    assert client.get("/static/echarts.LICENSE").status_code == 200


def test_mounted_in_the_service_only_its_pages_are_open(store: Path) -> None:
    from graspbo.service import StudyService
    from graspbo.service.app import create_app as create_service

    token = "t" * 32
    application = create_service(StudyService(store), token=token,
                                 open_paths=public_paths("/dashboard"))
    mount(application, store, "/dashboard")
    client = TestClient(application)
    assert client.get("/dashboard/").status_code == 200
    assert client.get("/dashboard/static/run.js").status_code == 200
    assert client.get("/dashboard/api/runs").status_code == 401
    assert client.get("/dashboard/api/picture", params={"name": "mug-free"}).status_code == 401
    assert client.get("/dashboard/api/campaign", params={"name": "camp"}).status_code == 401
    assert client.get("/dashboard/runs/mug-free/trials/0/picture.png").status_code == 401
    assert client.get("/dashboard/campaign").status_code == 200
    assert client.get("/dashboard/static/campaign.js").status_code == 200
    assert client.get("/studies").status_code == 401
    authorized = {"Authorization": f"Bearer {token}"}
    runs = client.get("/dashboard/api/runs", headers=authorized)
    assert runs.status_code == 200
    assert len(runs.json()["runs"]) == 5
    assert client.get("/studies", headers=authorized).status_code == 200


def test_command_refuses_a_missing_store_in_one_line(tmp_path: Path) -> None:
    missing = tmp_path / "missing.db"
    done = subprocess.run([sys.executable, "-m", "graspbo", "dashboard", "--store", str(missing)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip() == f"graspbo: error: no run store at {missing}"
    assert not missing.exists()


def test_a_read_disturbed_once_is_tried_again(store: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []
    read = ReadOnlyRunStore.list_runs

    def disturbed(self: ReadOnlyRunStore, every: int) -> list[RunRecord]:
        calls.append(1)
        if len(calls) % every:
            raise sqlite3.DatabaseError("database disk image is malformed")
        return read(self)

    client = TestClient(create_app(store))
    monkeypatch.setattr(ReadOnlyRunStore, "list_runs", lambda self: disturbed(self, 2))
    assert len(client.get("/api/runs").json()["runs"]) == 5
    assert len(calls) == 2
    monkeypatch.setattr(ReadOnlyRunStore, "list_runs", lambda self: disturbed(self, 1000))
    reply = client.get("/api/runs")
    assert reply.status_code == 503
    assert "malformed" in reply.json()["detail"]
    assert len(calls) == 4


def test_command_stops_on_sigterm_with_exit_code_0(store: Path) -> None:
    process = subprocess.Popen([sys.executable, "-m", "graspbo", "dashboard", "--store",
                                str(store), "--port", "0"], stderr=subprocess.PIPE, text=True)
    try:
        assert process.stderr is not None
        banner = process.stderr.readline()  # printed once the socket listens
        url = banner.split(" at ")[1].split()[0]
        assert httpx.get(f"{url}api/runs", timeout=10).status_code == 200
        began = time.monotonic()
        process.send_signal(signal.SIGTERM)
        code = process.wait(timeout=30)
    finally:
        process.kill()
        process.wait()
    assert time.monotonic() - began < 2.0
    assert code == 0
