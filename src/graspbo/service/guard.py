"""ASGI middleware in front of the API: bearer-token check and request-body size limit.

The token is checked before the body is read, so an unauthenticated request never reaches
validation; a body larger than the limit is refused with 413 from its declared length or,
without one, as soon as the bytes received pass the limit.
"""

from __future__ import annotations

import hmac
import json
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Any

from starlette.exceptions import HTTPException

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

#: Default largest request body, bytes: a report of three 4 x 4 patches is about 5 kB.
DEFAULT_MAX_BODY = 256 * 1024


class BodyTooLarge(HTTPException):
    """Raised while the body is read once it passes the limit (reported as 413)."""

    def __init__(self, limit: int) -> None:
        super().__init__(status_code=413, detail=f"request body larger than {limit} bytes")


async def _reply(send: Send, status: int, detail: str, headers: dict[str, str]) -> None:
    body = json.dumps({"detail": detail}).encode()
    raw = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    raw += [(k.encode(), v.encode()) for k, v in headers.items()]
    await send({"type": "http.response.start", "status": status, "headers": raw})
    await send({"type": "http.response.body", "body": body})


class Guard:
    """Refuse requests without the bearer token (401) or with an oversized body (413).

    Parameters
    ----------
    app : ASGI application
        The application behind the guard.
    token : str
        The bearer token; compared in constant time.
    max_body : int
        Largest accepted request body, bytes.
    open_paths : set of str
        Paths served without a token (the health check).
    """

    def __init__(self, app: ASGIApp, *, token: str, max_body: int = DEFAULT_MAX_BODY,
                 open_paths: frozenset[str] = frozenset({"/health"})) -> None:
        if not token:
            raise ValueError("the bearer token must not be empty")
        self.app = app
        self._expected = f"Bearer {token}".encode()
        self.max_body = int(max_body)
        self.open_paths = open_paths

    def _authorized(self, scope: Scope) -> bool:
        supplied = b""
        for key, value in scope.get("headers", ()):
            if key.lower() == b"authorization":
                supplied = value
                break
        # Compare the whole header in constant time; accept any case of the scheme name.
        if supplied[:7].lower() == b"bearer ":
            supplied = b"Bearer " + supplied[7:]
        return hmac.compare_digest(supplied, self._expected)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        if scope.get("path") not in self.open_paths and not self._authorized(scope):
            await _reply(send, 401, "missing or wrong bearer token",
                         {"www-authenticate": 'Bearer realm="graspbo"'})
            return
        for key, value in scope.get("headers", ()):
            if key.lower() == b"content-length":
                try:
                    declared = int(value)
                except ValueError:
                    await _reply(send, 400, "invalid content-length header", {})
                    return
                if declared > self.max_body:
                    await _reply(send, 413, f"request body larger than {self.max_body} bytes",
                                 {})
                    return
        received = 0

        async def limited() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_body:
                    raise BodyTooLarge(self.max_body)
            return message

        await self.app(scope, limited, send)
