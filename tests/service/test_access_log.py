"""The access log middleware: one line per request with method, path, status and duration."""

from __future__ import annotations

import asyncio
import io
import threading

import pytest

from graspbo.service.access_log import AccessLog


def _run(app, scope: dict) -> list[dict]:
    sent: list[dict] = []

    async def receive() -> dict:
        return {"type": "http.request", "body": b"", "more_body": False}

    async def send(message: dict) -> None:
        sent.append(message)

    # in a thread of its own: a test before this one (a browser test's driver) may have left
    # an event loop running in this thread, where asyncio.run refuses to start another
    failures: list[BaseException] = []

    def call() -> None:
        try:
            asyncio.run(app(scope, receive, send))
        except BaseException as error:  # re-raised in the test's thread
            failures.append(error)

    thread = threading.Thread(target=call)
    thread.start()
    thread.join()
    if failures:
        raise failures[0]
    return sent


async def _created(scope, receive, send) -> None:
    await send({"type": "http.response.start", "status": 201, "headers": []})
    await send({"type": "http.response.body", "body": b"{}"})


def _scope(**changes) -> dict:
    scope = {"type": "http", "method": "POST", "path": "/studies/box/ask",
             "query_string": b"reissue=true", "client": ("127.0.0.1", 5123),
             "headers": [(b"authorization", b"Bearer secret-token-value")]}
    return {**scope, **changes}


def test_a_request_is_one_line_with_time_client_method_path_status_and_duration() -> None:
    stream = io.StringIO()
    ticks = iter([10.0, 10.0123])
    app = AccessLog(_created, stream=stream, clock=lambda: next(ticks),
                    wall=lambda: 1_700_000_000.5)
    sent = _run(app, _scope())
    assert [m["type"] for m in sent] == ["http.response.start", "http.response.body"]
    assert stream.getvalue() == ("2023-11-14T22:13:20.500Z 127.0.0.1 POST "
                                 "/studies/box/ask?reissue=true 201 12.3ms\n")
    assert "secret" not in stream.getvalue()


def test_a_failed_handler_is_logged_as_500_and_still_raises() -> None:
    async def broken(scope, receive, send) -> None:
        raise RuntimeError("boom")

    stream = io.StringIO()
    app = AccessLog(broken, stream=stream)
    with pytest.raises(RuntimeError, match="boom"):
        _run(app, _scope(method="GET", path="/studies", query_string=b"", client=None))
    line = stream.getvalue()
    assert line.count("\n") == 1 and " - GET /studies 500 " in line and line.endswith("ms\n")


def test_lifespan_messages_are_not_logged() -> None:
    stream = io.StringIO()
    seen = []

    async def lifespan(scope, receive, send) -> None:
        seen.append(scope["type"])

    _run(AccessLog(lifespan, stream=stream), {"type": "lifespan"})
    assert seen == ["lifespan"] and stream.getvalue() == ""
