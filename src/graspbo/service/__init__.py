"""The ask/tell study service for real robots: study management over the run store, and its
HTTP API.

:class:`StudyService` and :class:`StudyConfig` need only graspbo itself; :func:`create_app`
(the FastAPI application) needs the ``service`` extra: ``pip install graspbo[service]``.
"""

from __future__ import annotations

from typing import Any

from graspbo.service.config import REAL_ROBOT_WEIGHTS, STUDY_KIND, StudyConfig
from graspbo.service.errors import (
    InvalidInputError,
    ServiceError,
    StudyConflictError,
    StudyNotFoundError,
)
from graspbo.service.studies import StudyService

#: The packages of the ``service`` extra, by import name.
SERVICE_PACKAGES = ("fastapi", "uvicorn", "pydantic")


def missing_service_packages() -> list[str]:
    """Import names of the ``service`` extra's packages that are not installed."""
    from importlib.util import find_spec

    return [name for name in SERVICE_PACKAGES if find_spec(name) is None]


def __getattr__(name: str) -> Any:
    if name == "create_app":
        missing = missing_service_packages()
        if missing:
            raise ImportError(
                f"the HTTP service needs {', '.join(missing)}: install graspbo[service]"
            )
        from graspbo.service.app import create_app

        return create_app
    raise AttributeError(f"module 'graspbo.service' has no attribute {name!r}")


__all__ = [
    "REAL_ROBOT_WEIGHTS",
    "STUDY_KIND",
    "InvalidInputError",
    "ServiceError",
    "StudyConfig",
    "StudyConflictError",
    "StudyNotFoundError",
    "StudyService",
    "create_app",
    "missing_service_packages",
]
