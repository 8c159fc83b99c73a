"""A dashboard served on a free loopback port, a headless Chromium driven by Playwright, and
stores written by graspbo's own code (a simulated run, a campaign, a robustness check)."""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("uvicorn")

from made_runs import (
    CHECKED_RUN,
    OBJECTS_CAMPAIGN,
    SIM_RUN,
    write_campaign,
    write_checked_run,
    write_sim_run,
)
from served import ConsoleLog, Served

#: The browser the tests drive: Debian's chromium package, or the one this variable names.
CHROMIUM_ENV = "GRASPBO_CHROMIUM"
CHROMIUM = os.environ.get(CHROMIUM_ENV) or shutil.which("chromium") or "/usr/bin/chromium"


@pytest.fixture
def serve() -> Iterator[Callable[[Any], Served]]:
    """Serve applications for the test (stopped at teardown)."""
    servers: list[Served] = []

    def start(application: Any) -> Served:
        servers.append(Served(application))
        return servers[-1]

    yield start
    for server in servers:
        server.stop()


@pytest.fixture(scope="session")
def browser() -> Iterator[Any]:
    """Headless Chromium (skips, saying why, when Playwright or the browser is missing)."""
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="browser tests need playwright: pip install "
        "'graspbo[dashboard-test]'")
    if not Path(CHROMIUM).is_file():
        pytest.skip(f"browser tests need Chromium at {CHROMIUM} (apt-get install chromium, or "
                    f"set {CHROMIUM_ENV})")
    with sync_api.sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield launched
        launched.close()


@pytest.fixture
def page(browser: Any) -> Iterator[tuple[Any, ConsoleLog]]:
    """A fresh 1400 x 1000 page and the log of its console errors."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    opened = context.new_page()
    yield opened, ConsoleLog(opened)
    context.close()


@pytest.fixture(scope="session")
def made_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store holding a tiny simulated run (``SIM_RUN``), a small campaign of Table IV, a
    tinier one of Table II and a run with its robustness check and summary (``CHECKED_RUN``);
    only read by the tests."""
    path = tmp_path_factory.mktemp("made") / "runs.db"
    write_sim_run(path, SIM_RUN)
    write_campaign(path)
    write_campaign(path, OBJECTS_CAMPAIGN)
    write_checked_run(path, CHECKED_RUN)
    return path
