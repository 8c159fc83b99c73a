"""Files the store must refuse without modifying them, and paths it cannot write."""

from __future__ import annotations

import hashlib
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from store_helpers import make_trial

from graspbo.store import SCHEMA_VERSION, RunStore, StoreError


def _fingerprint(directory: Path) -> dict[str, str]:
    """Content hash of every file in ``directory`` (so extra -wal/-shm files show up too)."""
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(directory.iterdir())
    }


def _store_with_trials(path: Path, n: int = 40) -> None:
    rng = np.random.default_rng(1)
    with RunStore(path) as store:
        store.create_run("r", {"object": "mug"}, 0)
        for i in range(n):
            store.append_trial("r", make_trial(i, rng))


def _assert_refused_unchanged(path: Path, message: str) -> None:
    before = _fingerprint(path.parent)
    with pytest.raises(StoreError, match=message):
        RunStore(path)
    assert _fingerprint(path.parent) == before


def test_a_text_file_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "notes.db"
    path.write_text("these are my notes, not a database\n" * 20)
    _assert_refused_unchanged(path, "not an SQLite database")


def test_a_newer_schema_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "runs.db"
    _store_with_trials(path, 3)
    connection = sqlite3.connect(path)
    connection.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    connection.close()
    _assert_refused_unchanged(path, rf"newer graspbo \(store schema {SCHEMA_VERSION + 1}")


def test_another_applications_database_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "other.db"
    connection = sqlite3.connect(path)
    connection.execute("CREATE TABLE contacts (name TEXT)")
    connection.execute("INSERT INTO contacts VALUES ('ada')")
    connection.commit()
    connection.close()
    _assert_refused_unchanged(path, "another application")


def test_a_store_with_damaged_pages_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "runs.db"
    _store_with_trials(path, 200)
    page_size = 4096
    data = bytearray(path.read_bytes())
    assert len(data) > 4 * page_size
    rng = np.random.default_rng(5)
    garbage = rng.integers(0, 256, 2 * page_size, dtype=np.uint8).tobytes()
    data[2 * page_size : 4 * page_size] = garbage
    path.write_bytes(bytes(data))
    _assert_refused_unchanged(path, "corrupt")


def test_a_store_with_damaged_schema_page_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "runs.db"
    _store_with_trials(path, 5)
    data = bytearray(path.read_bytes())
    data[100:4096] = b"\xff" * (4096 - 100)  # keep the 100-byte header, wreck the schema b-tree
    path.write_bytes(bytes(data))
    _assert_refused_unchanged(path, "corrupt")


def test_a_truncated_store_is_refused_and_left_unchanged(tmp_path):
    path = tmp_path / "runs.db"
    _store_with_trials(path, 200)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2 + 123])
    _assert_refused_unchanged(path, "corrupt")


def test_an_empty_file_becomes_a_store(tmp_path):
    path = tmp_path / "runs.db"
    path.touch()
    with RunStore(path) as store:
        store.create_run("r", {}, 0)
    with RunStore(path) as store:
        assert [r.name for r in store.list_runs()] == ["r"]


@pytest.mark.parametrize(
    ("make_path", "message"),
    [
        (lambda tmp: tmp / "missing-dir" / "runs.db", "does not exist"),
        (lambda tmp: tmp, "is a directory"),
    ],
)
def test_unusable_paths_give_a_store_error(tmp_path, make_path, message):
    with pytest.raises(StoreError, match=message):
        RunStore(make_path(tmp_path))


def test_a_path_below_a_regular_file_gives_a_store_error(tmp_path):
    blocker = tmp_path / "plain-file"
    blocker.write_text("x")
    with pytest.raises(StoreError, match="does not exist"):
        RunStore(blocker / "runs.db")
    assert blocker.read_text() == "x"


def test_a_store_in_wal_mode_with_the_current_schema(tmp_path):
    path = tmp_path / "runs.db"
    RunStore(path).close()
    connection = sqlite3.connect(path)
    try:
        assert connection.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert connection.execute("PRAGMA user_version").fetchone()[0] == SCHEMA_VERSION
    finally:
        connection.close()


def test_a_newer_schema_still_in_the_wal_of_an_open_writer_is_refused(tmp_path):
    path = tmp_path / "runs.db"
    _store_with_trials(path, 3)
    writer = sqlite3.connect(path)  # stays open, so the version change lives in the -wal file
    try:
        writer.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
        writer.commit()
        wal = path.with_name(path.name + "-wal")
        assert wal.stat().st_size > 0
        before = (path.read_bytes(), wal.read_bytes())
        with pytest.raises(StoreError, match="newer graspbo"):
            RunStore(path)
        assert (path.read_bytes(), wal.read_bytes()) == before
    finally:
        writer.close()
