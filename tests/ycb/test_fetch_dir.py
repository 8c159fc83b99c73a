"""Where fetched YCB objects go by default: ``ycb/`` in the graspbo cache, found without the
simulator (:func:`graspbo.cache.cache_dir`)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from graspbo.ycb.fetch import fetch_dir


def test_the_cache_variable_wins(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GRASPBO_CACHE_DIR", str(tmp_path / "mine"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert fetch_dir() == tmp_path / "mine" / "ycb"
    assert (tmp_path / "mine").is_dir()


def test_then_the_xdg_cache_then_the_home_cache(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("GRASPBO_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert fetch_dir() == tmp_path / "xdg" / "graspbo" / "ycb"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert fetch_dir() == tmp_path / "home" / ".cache" / "graspbo" / "ycb"


def test_the_fetcher_loads_no_simulator() -> None:
    code = ("import sys, graspbo.ycb, graspbo.ycb.fetch as f; f.fetch_dir(); "
            "print(sorted(m for m in sys.modules if m.startswith(('graspbo.sim', 'pybullet'))))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]"
