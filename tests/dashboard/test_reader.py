"""The dashboard reads a store without writing to it, in a read-only directory too."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sqlite3
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from fake_runs import fake_trial, write_run, write_sample_store

from graspbo.store import ReadOnlyRunStore, RunStore, StoreError

SRC = Path(__file__).resolve().parents[2] / "src"


def _snapshot(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def test_reads_runs_and_trials_and_changes_no_file(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    write_sample_store(store)
    before = _snapshot(tmp_path)
    with ReadOnlyRunStore(store) as reader:
        assert [r.name for r in reader.list_runs()][:2] == ["mug-free", "robot-study"]
        assert reader.get_run("mug-free").n_trials == 12
        assert [t.index for t in reader.trials("mug-free")] == list(range(12))
        assert not hasattr(reader, "create_run")  # a reader has no writers
    assert _snapshot(tmp_path) == before


def test_sees_trials_a_writer_commits_while_it_holds_the_store(tmp_path: Path) -> None:
    store = tmp_path / "runs.db"
    with RunStore(store) as writer:
        write_run(writer, "live", 2, finish=False)
        assert store.with_name("runs.db-wal").exists()
        with ReadOnlyRunStore(store) as reader:
            assert reader.get_run("live").n_trials == 2
        writer.append_trial("live", fake_trial(2))
        with ReadOnlyRunStore(store) as reader:
            assert reader.get_run("live").n_trials == 3


def test_refuses_what_is_not_a_readable_graspbo_store(tmp_path: Path) -> None:
    missing = tmp_path / "missing.db"
    with pytest.raises(StoreError, match="no run store"):
        ReadOnlyRunStore(missing)
    assert not missing.exists()
    text = tmp_path / "notes.db"
    text.write_text("hello")
    with pytest.raises(StoreError, match="not an SQLite database"):
        ReadOnlyRunStore(text)
    other = tmp_path / "other.db"
    with sqlite3.connect(other) as connection:
        connection.execute("CREATE TABLE t (a)")
    with pytest.raises(StoreError, match="another application"):
        ReadOnlyRunStore(other)
    newer = tmp_path / "newer.db"
    RunStore(newer).close()
    with sqlite3.connect(newer) as connection:
        connection.execute("PRAGMA user_version = 99")
    with pytest.raises(StoreError, match="schema 99"):
        ReadOnlyRunStore(newer)


@pytest.fixture
def read_only_folder() -> Iterator[Path]:
    """A folder outside pytest's private tmp tree (others may enter it), removed afterwards."""
    folder = Path(tempfile.mkdtemp(prefix="graspbo-dashboard-ro-"))
    folder.chmod(0o755)
    yield folder / "store"
    for path in folder.rglob("*"):
        path.chmod(0o755 if path.is_dir() else 0o644)
    shutil.rmtree(folder)


def _as_other_user(code: str) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a Python process that cannot write the read-only folder: this user when
    it is not root, else root without its capabilities (root would write anyway; without
    ``CAP_DAC_OVERRIDE`` the files' modes bind it as they bind their owner, and it can still
    read a checkout in a folder only root may enter)."""
    prefix: list[str] = []
    if os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if setpriv is None:
            pytest.skip("as root, this test needs setpriv to drop root's capabilities")
        prefix = [setpriv, "--bounding-set=-all", "--inh-caps=-all"]
    environment = {**os.environ, "PYTHONPATH": str(SRC)}
    probe = subprocess.run([*prefix, sys.executable, "-c", "import graspbo.dashboard"],
                           capture_output=True, text=True, timeout=120, env=environment)
    if probe.returncode != 0:
        pytest.skip(f"the reading process cannot import graspbo from {SRC}: "
                    f"{probe.stderr.strip().splitlines()[-1:]}")
    return subprocess.run([*prefix, sys.executable, "-c", code], capture_output=True,
                          text=True, timeout=120, env=environment)


READ = """
import json
from fastapi.testclient import TestClient
from graspbo.dashboard import create_app
from graspbo.store import RunStore, StoreError
try:
    RunStore({store!r})
    opened = True
except StoreError:
    opened = False
client = TestClient(create_app({store!r}))
runs = client.get("/api/runs").json()["runs"]
trials = client.get("/api/run", params={{"name": "mug-free"}}).json()["trials"]["table"]["rows"]
print(json.dumps({{"runstore": opened, "runs": len(runs), "trials": len(trials)}}))
"""


@pytest.mark.parametrize("writer_open", [False, True], ids=["closed", "writer-open"])
def test_serves_a_store_in_a_read_only_directory(read_only_folder: Path,
                                                 writer_open: bool) -> None:
    read_only_folder.mkdir()
    store = read_only_folder / "runs.db"
    write_sample_store(store)
    writer = RunStore(store) if writer_open else None
    try:
        for path in read_only_folder.iterdir():
            path.chmod(stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
        read_only_folder.chmod(0o555)
        before = _snapshot(read_only_folder)
        done = _as_other_user(READ.format(store=str(store)))
        assert done.returncode == 0, done.stderr
        # RunStore itself refuses a store it could not write: hence the dashboard's reader.
        assert json.loads(done.stdout) == {"runstore": False, "runs": 5, "trials": 12}
        assert _snapshot(read_only_folder) == before
    finally:
        if writer is not None:
            writer.close()
