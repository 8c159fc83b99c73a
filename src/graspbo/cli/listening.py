"""What ``graspbo serve`` and ``graspbo dashboard`` share: the listening socket and the uvicorn
server that runs until a stop signal, then lets the process end with exit code 0."""

from __future__ import annotations

import ipaddress
import signal
import socket
from types import FrameType
from typing import Any

from graspbo.cli.app import fail


def is_loopback(host: str) -> bool:
    """Whether ``host`` names this machine only (``localhost``, 127.0.0.0/8, ``::1``)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def listen(host: str, port: int) -> socket.socket:
    """A listening socket on ``host:port`` (port 0 picks a free one)."""
    try:
        family, kind, proto, _, address = socket.getaddrinfo(
            host, port, type=socket.SOCK_STREAM)[0]
        sock = socket.socket(family, kind, proto)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(128)
    except OSError as error:
        raise fail(f"cannot listen on {host}:{port}: {error}") from None
    return sock


def run_until_stopped(application: Any, sock: socket.socket) -> None:
    """Serve ``application`` (ASGI) on ``sock`` until SIGINT or SIGTERM.

    Requests in flight are answered first. Uvicorn takes the stop signals over as it starts and,
    once it has shut down, re-raises the one it stopped for; a stop asked for is how a server
    ends, not a failure, so that signal then meets a handler that lets the process end with 0.
    """
    import uvicorn

    server = uvicorn.Server(uvicorn.Config(application, log_level="warning", access_log=False))
    for stop in (signal.SIGINT, signal.SIGTERM):
        signal.signal(stop, _stopped)
    server.run(sockets=[sock])


def _stopped(signum: int, frame: FrameType | None) -> None:
    """The handler uvicorn's re-raised stop signal meets: the server is down, nothing to do."""
