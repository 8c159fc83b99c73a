"""``runs list|show|export`` and ``report`` read a store in a folder they cannot write."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from graspbo.store import RunStore, TrialRecord

SRC = Path(__file__).resolve().parents[2] / "src"


def _write_store(path: Path) -> None:
    with RunStore(path) as store:
        store.create_run("mug-run", {"kind": "optimize", "n_init": 2}, 0)
        for i in range(3):
            store.append_trial("mug-run", TrialRecord(index=i, phase="init", x=(0.1 * i, 0.2),
                                                      y=0.25 * i, components={"Q_f": 1.0}))
        store.finish_run("mug-run")


def _reader_prefix() -> list[str]:
    """Run as this user when it is not root, else as ``nobody`` (root writes anywhere)."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("as root, this test needs setpriv to read as another user")
    return [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups"]


def _graspbo(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*_reader_prefix(), sys.executable, "-m", "graspbo", *args],
                          capture_output=True, text=True, timeout=300, cwd=cwd,
                          env={**os.environ, "PYTHONPATH": str(SRC),
                               "GRASPBO_CACHE_DIR": str(cwd / "cache")})


@pytest.fixture
def tmp_path() -> Iterator[Path]:
    """A scratch folder another user can reach (pytest's own lie under a private folder)."""
    with tempfile.TemporaryDirectory() as directory:
        os.chmod(directory, 0o755)
        yield Path(directory)


def test_a_store_in_a_read_only_folder_can_be_listed_shown_and_exported(tmp_path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    _write_store(folder / "runs.db")
    out = tmp_path / "out"
    out.mkdir()
    os.chmod(out, 0o777)  # the reader writes its export here
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir()}
    os.chmod(folder, stat.S_IRUSR | stat.S_IXUSR | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH
             | stat.S_IXOTH)
    os.chmod(folder / "runs.db", 0o444)
    try:
        listed = _graspbo("runs", "list", "--store", str(folder / "runs.db"), "--format",
                          "json", cwd=out)
        shown = _graspbo("runs", "show", "mug-run", "--store", str(folder / "runs.db"),
                         cwd=out)
        exported = _graspbo("runs", "export", "--store", str(folder / "runs.db"), "--out",
                            str(out / "trials.csv"), cwd=out)
    finally:
        os.chmod(folder, 0o755)
    assert listed.returncode == 0, listed.stderr
    assert [r["name"] for r in json.loads(listed.stdout)] == ["mug-run"]
    assert shown.returncode == 0 and "mug-run" in shown.stdout, shown.stderr
    assert exported.returncode == 0, exported.stderr
    assert len((out / "trials.csv").read_text().splitlines()) == 4  # header + 3 trials
    after = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir()}
    assert after == before
