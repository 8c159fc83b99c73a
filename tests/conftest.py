"""Fixtures for the whole suite: real YCB meshes read in place, a private model cache."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

YCB_DIR = Path(__file__).resolve().parents[2] / "shared" / "ycb"
if not YCB_DIR.is_dir():
    YCB_DIR = Path("/work/shared/ycb")


@pytest.fixture(scope="session", autouse=True)
def private_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """Generated URDFs, V-HACD compounds and capability maps go to a temporary cache (shared by
    the whole session, subprocesses included; one a pytest-xdist worker), not the user's."""
    path = tmp_path_factory.mktemp("graspbo_cache")
    patch = pytest.MonkeyPatch()
    patch.setenv("GRASPBO_CACHE_DIR", str(path))
    yield path
    patch.undo()


@pytest.fixture(scope="session")
def ycb_dir() -> Path:
    """The directory of real YCB meshes (skips when it is absent)."""
    if not YCB_DIR.is_dir():
        pytest.skip(f"YCB meshes not found at {YCB_DIR}")
    return YCB_DIR
