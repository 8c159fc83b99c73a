"""The service's request log: one line per HTTP request, written as its reply ends.

A line reads ``<UTC time> <client> <method> <path[?query]> <status> <milliseconds>ms``, e.g.
``2025-05-01T12:00:00.123Z 127.0.0.1 POST /studies/box/tell 200 4.1ms``. The status of a
request whose handler failed before replying is 500, as the server then answers. Headers
(the bearer token) and bodies are never written.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from datetime import UTC, datetime
from typing import TextIO

from graspbo.service.guard import ASGIApp, Message, Receive, Scope, Send


def access_line(scope: Scope, status: int, seconds: float, when: float) -> str:
    """The log line of a request (``scope``) answered with ``status`` in ``seconds``, having
    started at Unix time ``when``."""
    stamp = datetime.fromtimestamp(when, UTC).isoformat(timespec="milliseconds")
    client = scope.get("client")
    path = scope.get("path", "")
    query = scope.get("query_string", b"").decode("latin-1")
    target = f"{path}?{query}" if query else path
    return (f"{stamp.replace('+00:00', 'Z')} {client[0] if client else '-'} "
            f"{scope.get('method', '-')} {target} {status} {seconds * 1000.0:.1f}ms")


class AccessLog:
    """ASGI middleware writing an :func:`access_line` per HTTP request to ``stream``.

    Parameters
    ----------
    app : ASGI application
        The application it wraps (outermost, so refusals by the guard are logged too).
    stream : text stream
        Where the lines go; flushed after each.
    clock, wall : callable
        Monotonic seconds for the duration and Unix time for the stamp (replaceable in tests).
    """

    def __init__(self, app: ASGIApp, *, stream: TextIO,
                 clock: Callable[[], float] = time.perf_counter,
                 wall: Callable[[], float] = time.time) -> None:
        self.app = app
        self.stream = stream
        self.clock = clock
        self.wall = wall

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        when, start = self.wall(), self.clock()
        status = 500

        async def sending(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
            await send(message)

        try:
            await self.app(scope, receive, sending)
        finally:
            self.stream.write(access_line(scope, status, self.clock() - start, when) + "\n")
            self.stream.flush()
