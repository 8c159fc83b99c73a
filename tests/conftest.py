"""Fixtures for the whole suite: real YCB meshes read in place, a private model cache."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest

from graspbo.cache import CACHE_ENV

YCB_DIR = Path(__file__).resolve().parents[2] / "shared" / "ycb"
if not YCB_DIR.is_dir():
    YCB_DIR = Path("/work/shared/ycb")


#: The suite's private cache directory and the cache variable's value before the suite (``""``:
#: unset), set in :func:`pytest_configure` (once a pytest-xdist worker).
_CACHE: dict[str, str] = {}


def pytest_configure(config: pytest.Config) -> None:
    """Generated URDFs, V-HACD compounds and capability maps go to a temporary cache (shared by
    the whole session, subprocesses included), not the user's: set before any test module is
    imported, since some build robots at import, which writes their URDF parts to the cache."""
    _CACHE["before"] = os.environ.get(CACHE_ENV, "")
    _CACHE["path"] = tempfile.mkdtemp(prefix="graspbo_cache_")
    os.environ[CACHE_ENV] = _CACHE["path"]


def pytest_unconfigure(config: pytest.Config) -> None:
    """The private cache removed, the variable as it was."""
    if "path" not in _CACHE:
        return
    if _CACHE["before"]:
        os.environ[CACHE_ENV] = _CACHE["before"]
    else:
        os.environ.pop(CACHE_ENV, None)
    shutil.rmtree(_CACHE.pop("path"), ignore_errors=True)


@pytest.fixture(scope="session", autouse=True)
def private_cache() -> Path:
    """The suite's private cache directory (:func:`pytest_configure`)."""
    return Path(_CACHE["path"])


@pytest.fixture(scope="session")
def ycb_dir() -> Path:
    """The directory of real YCB meshes (skips when it is absent)."""
    if not YCB_DIR.is_dir():
        pytest.skip(f"YCB meshes not found at {YCB_DIR}")
    return YCB_DIR
