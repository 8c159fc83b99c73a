"""Real ``graspbo serve`` processes on loopback for the service tests: the box study, a fake
clock, the server handle and its launcher, a read-only snapshot of a store (the fixtures are
in this directory's conftest.py)."""

from __future__ import annotations

import os
import re
import signal
import sqlite3
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from graspbo.robot import Client

_READY = re.compile(r"at (http://\S+) ")

#: A small box object: 8 x 6 x 10 cm on the table, centred above the origin.
BOX_STUDY = {
    "bounds": {"lower": [-0.04, -0.03, 0.0], "upper": [0.04, 0.03, 0.10]},
    "center": [0.0, 0.0, 0.05],
}


#: The same box as study settings for :class:`graspbo.service.StudyConfig`.
BOX = {"bounds_lower": (-0.04, -0.03, 0.0), "bounds_upper": (0.04, 0.03, 0.1),
       "center": (0.0, 0.0, 0.05)}


class Clock:
    """A settable clock."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def box_y(x: list[float]) -> float:
    """A smooth score of a point, best 1 cm from the origin along each axis."""
    return float(-np.sum((np.asarray(x[:3]) - 0.01) ** 2))


@dataclass
class Server:
    """A running server process and how to reach it."""

    store: Path
    token: str
    token_file: Path
    process: subprocess.Popen[str]
    url: str
    clients: list[Client] = field(default_factory=list)

    def client(self) -> Client:
        """A client with the right token (closed at teardown)."""
        client = Client(self.url, token=self.token)
        self.clients.append(client)
        return client

    def kill(self) -> None:
        """SIGKILL the process and reap it."""
        if self.process.poll() is None:
            os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=30)

    def stop(self) -> None:
        """Close the clients and stop the process."""
        for client in self.clients:
            client.close()
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.kill()
        if self.process.stderr is not None:
            self.process.stderr.close()


def launch(store: Path, token_file: Path, token: str, *extra: str) -> Server:
    """Start ``graspbo serve`` on a free loopback port and wait until it listens."""
    process = subprocess.Popen(
        [sys.executable, "-m", "graspbo", "serve", "--store", str(store), "--port", "0",
         "--token-file", str(token_file), *extra],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
    )
    assert process.stderr is not None
    deadline = time.monotonic() + 60.0
    lines = []
    while time.monotonic() < deadline:
        line = process.stderr.readline()
        if not line:
            break
        lines.append(line)
        found = _READY.search(line)
        if found:
            return Server(store, token, token_file, process, found.group(1))
    process.kill()
    process.wait()
    raise RuntimeError("server did not start: " + "".join(lines))


def store_snapshot(store: Path) -> dict[str, list[tuple]]:
    """Every row of every table of the store (read-only), to show a request changed nothing."""
    connection = sqlite3.connect(f"{store.resolve().as_uri()}?mode=ro", uri=True)
    try:
        tables = [row[0] for row in connection.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
        return {table: sorted(connection.execute(f"SELECT * FROM {table}").fetchall(),
                              key=repr)
                for table in tables}
    finally:
        connection.close()
