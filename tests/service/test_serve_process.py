"""A ``graspbo serve`` process: SIGTERM stops it at once with exit code 0, and it logs every
request (method, path, status, duration) beside the store, to a file or to stderr."""

from __future__ import annotations

import re
import signal
import time

import httpx
from service_harness import BOX_STUDY

_LINE = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z 127\.0\.0\.1 (GET|POST) (\S+) "
                   r"(\d{3}) \d+\.\dms$")


def test_sigterm_stops_the_server_within_two_seconds_with_exit_code_0(start) -> None:
    server = start()
    client = server.client()  # a robot's keep-alive connection stays open
    client.create_study("box", n_init=2, iterations=2, hyperparameters="map", **BOX_STUDY)
    client.ask("box")
    began = time.monotonic()
    server.process.send_signal(signal.SIGTERM)
    code = server.process.wait(timeout=30)
    assert time.monotonic() - began < 2.0
    assert code == 0


def _requests(server) -> None:
    assert httpx.get(f"{server.url}/health").status_code == 200
    assert httpx.post(f"{server.url}/studies/box/ask").status_code == 401
    server.client().create_study("box", n_init=2, iterations=2, **BOX_STUDY)


def _entries(text: str) -> list[tuple[str, ...]]:
    matches = [_LINE.match(line) for line in text.splitlines()]
    assert all(matches), text
    return [m.groups() for m in matches if m]


def test_the_access_log_beside_the_store_has_a_line_per_request(start, tmp_path) -> None:
    server = start()
    _requests(server)
    server.stop()
    text = (tmp_path / "studies-access.log").read_text()
    assert _entries(text) == [("GET", "/health", "200"), ("POST", "/studies/box/ask", "401"),
                              ("POST", "/studies", "201")]
    assert server.token not in text


def test_the_access_log_goes_where_log_says(start, tmp_path) -> None:
    server = start("--log", str(tmp_path / "logs" / "service.log"))
    _requests(server)
    server.stop()
    assert len(_entries((tmp_path / "logs" / "service.log").read_text())) == 3
    assert not (tmp_path / "studies-access.log").exists()
    server = start("--log", "-")
    _requests(server)
    server.process.terminate()
    server.process.wait(timeout=30)
    assert server.process.stderr is not None
    logged = [m.groups() for m in map(_LINE.match, server.process.stderr.read().splitlines())
              if m]
    assert logged == [("GET", "/health", "200"), ("POST", "/studies/box/ask", "401"),
                      ("POST", "/studies", "200")]  # the study exists: 200, not 201
