"""Fixtures of the service tests: tokens and real ``graspbo serve`` processes on loopback
(:mod:`service_harness` has the helpers the tests import)."""

from __future__ import annotations

import secrets
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from service_harness import Server, launch


@pytest.fixture
def token_file(tmp_path: Path) -> tuple[Path, str]:
    """A fresh token in a private file."""
    token = secrets.token_urlsafe(32)
    path = tmp_path / "token.txt"
    path.write_text(token + "\n")
    path.chmod(0o600)
    return path, token


@pytest.fixture
def start(tmp_path: Path, token_file: tuple[Path, str]) -> Iterator:
    """Start servers on the test's store (several in turn: restart after a kill)."""
    servers: list[Server] = []
    path, token = token_file

    def _start(*extra: str) -> Server:
        server = launch(tmp_path / "studies.db", path, token, *extra)
        servers.append(server)
        return server

    yield _start
    for server in servers:
        server.stop()


@pytest.fixture(scope="module")
def shared_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """One server for the tests of a module that do not need a store of their own."""
    directory = tmp_path_factory.mktemp("shared")
    token = secrets.token_urlsafe(32)
    path = directory / "token.txt"
    path.write_text(token)
    path.chmod(0o600)
    server = launch(directory / "studies.db", path, token)
    yield server
    server.stop()
