"""``runs list|show|export`` read a store in a folder they cannot write."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from graspbo.store import RunStore, TrialRecord


def _write_store(path: Path) -> None:
    with RunStore(path) as store:
        store.create_run("mug-run", {"kind": "optimize", "n_init": 2}, 0)
        for i in range(3):
            store.append_trial("mug-run", TrialRecord(index=i, phase="init", x=(0.1 * i, 0.2),
                                                      y=0.25 * i, components={"Q_f": 1.0}))
        store.finish_run("mug-run")


def _read_only(folder: Path, command: list[str]) -> list[str]:
    """``command`` run where ``folder`` cannot be written: in a private mount namespace with
    the folder bind-mounted read-only for root (root ignores file modes), else with the
    folder's write bits cleared."""
    if os.geteuid() == 0:
        if shutil.which("unshare") is None:
            pytest.skip("as root, this test needs unshare for a read-only bind mount")
        mount = f'mount --bind "{folder}" "{folder}" && mount -o remount,bind,ro "{folder}"'
        return ["unshare", "-m", "sh", "-c", f'{mount} && exec "$@"', "sh", *command]
    folder.chmod(0o555)
    return command


def _graspbo(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    command = _read_only(folder, [sys.executable, "-m", "graspbo", *args])
    return subprocess.run(command, capture_output=True, text=True, timeout=300)


def test_a_store_in_a_read_only_folder_can_be_listed_shown_and_exported(tmp_path) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    store = folder / "runs.db"
    _write_store(store)
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir()}
    try:
        probe = _graspbo(folder, "runs", "list", "--store", str(store), "--format", "json")
        if probe.returncode != 0 and "mount" in probe.stderr:
            pytest.skip(f"no read-only bind mount here: {probe.stderr.strip()}")
        shown = _graspbo(folder, "runs", "show", "mug-run", "--store", str(store))
        exported = _graspbo(folder, "runs", "export", "--store", str(store), "--out",
                            str(tmp_path / "trials.csv"))
        refused = _graspbo(folder, "runs", "export", "--store", str(store), "--out",
                           str(folder / "trials.csv"))
    finally:
        folder.chmod(0o755)
    assert probe.returncode == 0, probe.stderr
    assert [r["name"] for r in json.loads(probe.stdout)] == ["mug-run"]
    assert shown.returncode == 0 and "mug-run" in shown.stdout, shown.stderr
    assert exported.returncode == 0, exported.stderr
    assert len((tmp_path / "trials.csv").read_text().splitlines()) == 4  # header + 3 trials
    # The folder really is read-only for the commands: an export into it is refused.
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    after = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.iterdir()}
    assert after == before
