"""Fixtures of the experiment tests, on top of the suite's (tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def ycb_dir(ycb_dir: Path) -> str:
    """The YCB directory as the string the campaign settings and command lines take."""
    return str(ycb_dir)
