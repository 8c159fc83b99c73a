"""``graspbo serve`` refuses bad settings with one line and exit code 2; the service's
dependencies are needed only when it is used."""

from __future__ import annotations

import socket
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import graspbo.service
from graspbo.cli import app


def _serve(*args: str):
    return CliRunner().invoke(app, ["serve", *args])


def test_the_http_packages_are_imported_only_by_the_service() -> None:
    code = ("import sys, graspbo, graspbo.robot, graspbo.service, graspbo.cli; "
            "print(sorted(m for m in ('fastapi', 'uvicorn', 'httpx', 'starlette') "
            "if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "[]"


def test_serve_without_the_service_extra_says_what_to_install(monkeypatch, tmp_path) -> None:
    monkeypatch.setattr(graspbo.service, "missing_service_packages", lambda: ["fastapi"])
    token = tmp_path / "token.txt"
    token.write_text("t" * 32)
    result = _serve("--store", str(tmp_path / "s.db"), "--token-file", str(token))
    assert result.exit_code == 2
    assert "install graspbo[service]" in result.stderr and result.stderr.count("\n") == 1


@pytest.mark.parametrize(("content", "message"), [
    ("short", "at least 16"),
    ("", "one token"),
    ("two words here-and-there", "one token"),
])
def test_serve_refuses_weak_or_malformed_tokens(tmp_path, content, message) -> None:
    token = tmp_path / "token.txt"
    token.write_text(content)
    result = _serve("--store", str(tmp_path / "s.db"), "--token-file", str(token))
    assert result.exit_code == 2 and message in result.stderr
    assert not (tmp_path / "s.db").exists()


def test_serve_refuses_a_missing_token_file_a_bad_store_and_a_busy_port(tmp_path) -> None:
    result = _serve("--store", str(tmp_path / "s.db"), "--token-file", str(tmp_path / "none"))
    assert result.exit_code == 2 and "cannot read token file" in result.stderr
    token = tmp_path / "token.txt"
    token.write_text("t" * 32)
    token.chmod(0o600)
    not_a_store = tmp_path / "notes.db"
    not_a_store.write_text("my notes")
    result = _serve("--store", str(not_a_store), "--token-file", str(token))
    assert result.exit_code == 2 and "not a graspbo run store" in result.stderr
    assert not_a_store.read_text() == "my notes"
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        result = _serve("--store", str(tmp_path / "s.db"), "--token-file", str(token),
                        "--port", str(port))
    assert result.exit_code == 2 and f"cannot listen on 127.0.0.1:{port}" in result.stderr
