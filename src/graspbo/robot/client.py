"""Python client of the study service: create a study, ask for a pose, tell what happened.

Needs ``httpx`` (the ``service`` extra). Every method returns the server's JSON reply as plain
Python data; an error reply raises :class:`ServiceCallError` carrying the status code and the
server's message, which names the offending field for a 422. A body holding a number JSON cannot
carry (NaN, an infinity) is not sent: :class:`NonFiniteError` names its field.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from types import TracebackType
from typing import Any

from graspbo.robot.report import RobotReport


class ServiceCallError(RuntimeError):
    """The server answered with an error (or could not be reached: ``status`` 0)."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(f"HTTP {status}: {message}" if status else message)
        self.status = status
        self.message = message


class NonFiniteError(ValueError):
    """A request body holds NaN or an infinity, which JSON cannot carry; nothing was sent.

    Parameters
    ----------
    location : str
        The field, as the server names fields (``body.y``, ``body.report.fingertips.0.taxels...``).
    value : float
        The offending number.
    """

    def __init__(self, location: str, value: float) -> None:
        super().__init__(f"{location}: {value} is not a finite number (JSON cannot carry it); "
                         "nothing was sent")
        self.location = location
        self.value = value


def _check_finite(value: Any, location: str) -> None:
    """Raise :class:`NonFiniteError` for the first NaN or infinity in the JSON-ready ``value``."""
    if isinstance(value, float) and not math.isfinite(value):
        raise NonFiniteError(location, value)
    if isinstance(value, dict):
        for key, item in value.items():
            _check_finite(item, f"{location}.{key}")
    elif isinstance(value, list | tuple):
        for index, item in enumerate(value):
            _check_finite(item, f"{location}.{index}")


def read_token(path: str | os.PathLike[str]) -> str:
    """The bearer token in the file ``path`` (surrounding whitespace removed).

    Raises
    ------
    ValueError
        When the file cannot be read or holds no token.
    """
    try:
        token = Path(path).read_text(encoding="utf-8").strip()
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"cannot read token file {path}: {error}") from None
    if not token or any(ch.isspace() for ch in token):
        raise ValueError(f"token file {path} must hold one token (no spaces)")
    return token


def _message(detail: Any) -> str:
    """One line from an error reply's ``detail`` (a string, or a list of field errors)."""
    if isinstance(detail, list):
        parts = []
        for item in detail:
            if isinstance(item, dict):
                loc = ".".join(str(p) for p in item.get("loc", ()))
                parts.append(f"{loc}: {item.get('msg', '')}" if loc else str(item.get("msg")))
            else:
                parts.append(str(item))
        return "; ".join(parts)
    return str(detail)


class Client:
    """A connection to a graspbo study server.

    Parameters
    ----------
    url : str
        Base address, e.g. ``http://127.0.0.1:8765`` (``graspbo serve``'s default).
    token : str
        The bearer token.
    timeout : float
        Seconds to wait for each reply, default 120 (an ask with MCMC can take seconds).

    Use it as a context manager, or call :meth:`close`.
    """

    def __init__(self, url: str, *, token: str, timeout: float = 120.0) -> None:
        try:
            import httpx
        except ImportError:
            raise ImportError(
                "graspbo.robot.Client needs httpx: install graspbo[service]"
            ) from None
        self.url = url.rstrip("/")
        self._httpx = httpx
        self._http = httpx.Client(base_url=self.url, timeout=timeout,
                                  headers={"Authorization": f"Bearer {token}"})

    def close(self) -> None:
        """Close the connection pool."""
        self._http.close()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def _call(self, method: str, path: str, **kwargs: Any) -> Any:
        _check_finite(kwargs.get("json"), "body")
        try:
            response = self._http.request(method, path, **kwargs)
        except self._httpx.HTTPError as error:
            raise ServiceCallError(0, f"cannot reach {self.url}: {error}") from None
        if response.status_code >= 400:
            try:
                detail = response.json().get("detail", response.text)
            except ValueError:
                detail = response.text
            raise ServiceCallError(response.status_code, _message(detail))
        if response.headers.get("content-type", "").startswith("application/json"):
            return response.json()
        return response.text

    def health(self) -> dict[str, Any]:
        """The server's health check."""
        return self._call("GET", "/health")

    def create_study(self, name: str, **settings: Any) -> dict[str, Any]:
        """Create the study ``name`` (settings as in the API's ``StudyCreate``, e.g.
        ``max_pending=4`` for four robots sharing it); its status.

        An existing study with the same settings is returned unchanged.
        """
        return self._call("POST", "/studies", json={"name": name, **settings})

    def studies(self) -> list[str]:
        """Names of the server's studies."""
        return self._call("GET", "/studies")["studies"]

    def status(self, study: str) -> dict[str, Any]:
        """Progress, pending trials, best trial and settings of ``study``."""
        return self._call("GET", f"/studies/{study}")

    def ask(self, study: str, *, reissue: bool = False) -> dict[str, Any]:
        """The next trial: ``trial`` id, ``phase``, ``x``, ``params`` and ``pose`` (world and
        object frames). With ``reissue`` the pending trial handed out longest ago is handed out
        again."""
        return self._call("POST", f"/studies/{study}/ask",
                          params={"reissue": "true"} if reissue else None)

    def tell(
        self,
        study: str,
        trial: int | None = None,
        *,
        report: RobotReport | dict[str, Any] | None = None,
        y: float | None = None,
        x: list[float] | None = None,
        seconds: float | None = None,
    ) -> dict[str, Any]:
        """Tell a trial's result: a robot report (scored by the server) or a ready ``y``.

        ``x`` instead of ``trial`` tells a point of the client's own choice.

        Raises
        ------
        NonFiniteError
            A NaN or an infinity anywhere in the body (nothing is sent).
        ServiceCallError
            The server refused it, or could not be reached.
        """
        body: dict[str, Any] = {}
        if trial is not None:
            body["trial"] = int(trial)
        if x is not None:
            body["x"] = [float(v) for v in x]
        if report is not None:
            body["report"] = report.to_dict() if isinstance(report, RobotReport) else report
        if y is not None:
            body["y"] = float(y)
        if seconds is not None:
            body["seconds"] = float(seconds)
        return self._call("POST", f"/studies/{study}/tell", json=body)

    def pending(self, study: str) -> list[dict[str, Any]]:
        """Trials of ``study`` handed out and not told yet."""
        return self._call("GET", f"/studies/{study}/pending")

    def best(self, study: str) -> dict[str, Any]:
        """The best told trial of ``study``."""
        return self._call("GET", f"/studies/{study}/best")

    def trials(self, study: str) -> list[dict[str, Any]]:
        """Every told trial of ``study``."""
        return self._call("GET", f"/studies/{study}/trials")["trials"]

    def export(self, study: str, fmt: str = "json") -> str:
        """The study's run and trials as JSON or CSV text."""
        response = self._http.get(f"/studies/{study}/export", params={"format": fmt})
        if response.status_code >= 400:
            raise ServiceCallError(response.status_code, _message(response.json()["detail"]))
        return response.text
