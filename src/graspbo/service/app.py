"""The HTTP JSON API over a :class:`StudyService` (FastAPI); its OpenAPI spec at /openapi.json.

Every route but ``GET /health`` needs ``Authorization: Bearer <token>`` (see
:mod:`graspbo.service.guard`). Errors are JSON ``{"detail": ...}``: 401 token, 404 unknown
study or trial, 409 state conflict (trial told twice, as many trials pending as the study
allows, study complete), 413 body too large, 422 invalid field (``detail`` lists each offending
field's location ``loc`` and ``msg``), 503 store busy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Annotated, Any, Literal

from fastapi import Body, FastAPI, Query, Request
from fastapi import Path as PathParam
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, PlainTextResponse

from graspbo import __version__
from graspbo.grasp.normalization import MetricReferences
from graspbo.robot.report import FingertipReading, RobotReport
from graspbo.robot.taxels import TaxelLayout
from graspbo.service.config import StudyConfig
from graspbo.service.errors import InvalidInputError, ServiceError
from graspbo.service.guard import DEFAULT_MAX_BODY, Guard
from graspbo.service.objects import catalogue_geometry
from graspbo.service.schemas import (
    AskResponse,
    Health,
    PendingView,
    ReportBody,
    StudyCreate,
    StudyList,
    StudyStatus,
    TellRequest,
    TellResponse,
    TrialList,
    TrialView,
)
from graspbo.service.studies import StudyService
from graspbo.store import StoreError
from graspbo.store.names import NAME_PATTERN

StudyName = Annotated[str, PathParam(pattern=NAME_PATTERN, description="study name")]

_ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"description": "missing or wrong bearer token"},
    404: {"description": "no such study or trial"},
    409: {"description": "conflict with the study's state"},
    413: {"description": "request body too large"},
}


def _invalid(error: InvalidInputError) -> JSONResponse:
    return JSONResponse(status_code=422, content={"detail": [
        {"type": "value_error", "loc": list(error.location), "msg": error.message},
    ]})


def _robot_report(body: ReportBody) -> RobotReport:
    """The validated body as a :class:`RobotReport`; a field that does not fit is named."""
    tips = []
    for index, tip in enumerate(body.fingertips):
        try:
            tips.append(FingertipReading.from_dict(tip.model_dump()))
        except ValueError as error:
            raise InvalidInputError(("body", "report", "fingertips", index), str(error)) from None
    data = body.model_dump()
    data["fingertips"] = ()
    try:
        return replace(RobotReport.from_dict(data), fingertips=tuple(tips))
    except ValueError as error:
        raise InvalidInputError(("body", "report"), str(error)) from None


def _study_config(body: StudyCreate, ycb_dir: str | Path | None) -> StudyConfig:
    lower: Sequence[float]
    upper: Sequence[float]
    center: Sequence[float]
    scale: float | None  # None: the box radius (StudyConfig's default)
    if body.object is not None:
        geometry = catalogue_geometry(body.object, ycb_dir=ycb_dir)
        lower, upper = geometry.bounds_lower, geometry.bounds_upper
        center, scale = geometry.center, body.torque_scale or geometry.torque_scale
    else:
        assert body.bounds is not None and body.center is not None
        lower, upper, center = body.bounds.lower, body.bounds.upper, body.center
        scale = body.torque_scale
    frame = body.object_frame
    hand = body.hand
    try:
        return StudyConfig(
            bounds_lower=tuple(lower), bounds_upper=tuple(upper), center=tuple(center),
            object=body.object,
            object_position=None if frame is None else tuple(frame.position),
            object_orientation=(0.0, 0.0, 0.0, 1.0) if frame is None
            else tuple(frame.orientation),
            torque_scale=scale, objective=body.objective, weights=tuple(body.weights),
            alpha=body.alpha, n_init=body.n_init, iterations=body.iterations, seed=body.seed,
            optimizer=body.optimizer, hyperparameters=body.hyperparameters, space=body.space,
            stiffness=hand.stiffness, finger_length=hand.finger_length,
            n_fingers=hand.n_fingers, layout=TaxelLayout(**hand.taxels.model_dump()),
            pending_timeout=body.pending_timeout, max_pending=body.max_pending,
            references=None if body.references is None else MetricReferences(
                **body.references.model_dump(), source="given by the client"),
        )
    except ValueError as error:
        raise InvalidInputError(("body",), str(error)) from None


def create_app(
    service: StudyService,
    *,
    token: str,
    max_body: int = DEFAULT_MAX_BODY,
    ycb_dir: str | Path | None = None,
    open_paths: frozenset[str] = frozenset(),
) -> FastAPI:
    """The API over ``service``, guarded by ``token`` and the body limit ``max_body`` bytes.

    ``open_paths`` are served without the token besides ``/health``: the pages of a dashboard
    mounted into the application (:func:`graspbo.dashboard.mount`), which hold no data.
    """
    app = FastAPI(
        title="graspbo study service",
        version=__version__,
        description="Ask/tell grasp optimization for real robots over a graspbo run store.",
        docs_url=None,
        redoc_url=None,
    )
    app.add_middleware(Guard, token=token, max_body=max_body,
                       open_paths=frozenset({"/health"}) | open_paths)

    @app.exception_handler(RequestValidationError)
    async def _on_validation(_: Request, error: RequestValidationError) -> JSONResponse:
        # The offending input is not echoed: it may be NaN, which JSON cannot carry.
        return JSONResponse(status_code=422, content={"detail": [
            {"type": item.get("type", "value_error"), "loc": list(item.get("loc", ())),
             "msg": str(item.get("msg", ""))}
            for item in error.errors()
        ]})

    @app.exception_handler(InvalidInputError)
    async def _on_invalid(_: Request, error: InvalidInputError) -> JSONResponse:
        return _invalid(error)

    @app.exception_handler(ServiceError)
    async def _on_service(_: Request, error: ServiceError) -> JSONResponse:
        return JSONResponse(status_code=error.status, content={"detail": str(error)})

    @app.exception_handler(StoreError)
    async def _on_store(_: Request, error: StoreError) -> JSONResponse:
        return JSONResponse(status_code=503, content={"detail": str(error)})

    @app.get("/health", response_model=Health, tags=["server"])
    def health() -> dict[str, str]:
        """Liveness check; the only route served without the token."""
        return {"status": "ok", "version": __version__}

    @app.get("/studies", response_model=StudyList, responses=_ERRORS, tags=["studies"])
    def list_studies() -> dict[str, Any]:
        """Names of the store's studies, in creation order."""
        return {"studies": service.names()}

    @app.post("/studies", response_model=StudyStatus, status_code=201, responses={
        **_ERRORS, 200: {"model": StudyStatus, "description": "the study existed already"},
    }, tags=["studies"])
    def create_study(body: StudyCreate) -> Any:
        """Create a study; an existing one with the same settings is returned with 200 (with
        another budget: 409, unless ``extend_budget`` stores the new one)."""
        status, created = service.create(body.name, _study_config(body, ycb_dir),
                                         extend_budget=body.extend_budget)
        return status if created else JSONResponse(status_code=200, content=status)

    @app.get("/studies/{name}", response_model=StudyStatus, responses=_ERRORS, tags=["studies"])
    def study_status(name: StudyName) -> dict[str, Any]:
        """A study's answer (the grasp to execute), progress, pending trials, best trial and
        settings."""
        return service.status(name)

    @app.post("/studies/{name}/ask", response_model=AskResponse, responses=_ERRORS,
              tags=["trials"])
    def ask(
        name: StudyName,
        reissue: Annotated[bool, Query(
            description="hand out the pending trial asked longest ago again")] = False,
    ) -> dict[str, Any]:
        """The next trial to execute: its id and palm pose in the world and object frames."""
        return service.ask(name, reissue=reissue)

    @app.get("/studies/{name}/pending", response_model=list[PendingView], responses=_ERRORS,
             tags=["trials"])
    def pending(name: StudyName) -> list[dict[str, Any]]:
        """Trials handed out and not told yet."""
        return service.status(name)["pending"]

    @app.post("/studies/{name}/tell", response_model=TellResponse, responses=_ERRORS,
              tags=["trials"])
    def tell(name: StudyName, body: Annotated[TellRequest, Body()]) -> dict[str, Any]:
        """Store a trial's result (committed before the reply): a robot report or a ready y."""
        report = None if body.report is None else _robot_report(body.report)
        return service.tell(name, trial=body.trial, x=body.x, report=report, y=body.y,
                            seconds=body.seconds)

    @app.get("/studies/{name}/best", response_model=TrialView, responses=_ERRORS,
             tags=["trials"])
    def best(name: StudyName) -> dict[str, Any]:
        """The best told trial (highest y)."""
        return service.best(name)

    @app.get("/studies/{name}/trials", response_model=TrialList, responses=_ERRORS,
             tags=["trials"])
    def trials(name: StudyName) -> dict[str, Any]:
        """Every told trial, in index order."""
        return {"trials": service.trials(name)}

    @app.get("/studies/{name}/export", response_class=PlainTextResponse, responses=_ERRORS,
             tags=["studies"])
    def export(
        name: StudyName, format: Literal["json", "csv"] = "json"
    ) -> PlainTextResponse:
        """The study's run and trials as the store exports them (JSON or CSV)."""
        media = "text/csv" if format == "csv" else "application/json"
        return PlainTextResponse(service.export(name, format), media_type=media)

    _document_security(app)
    return app


def _document_security(app: FastAPI) -> None:
    """Add the bearer scheme to the OpenAPI spec (required everywhere but the health check)."""
    generate = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            schema = generate()
            schema.setdefault("components", {})["securitySchemes"] = {
                "bearer": {"type": "http", "scheme": "bearer"},
            }
            schema["security"] = [{"bearer": []}]
            schema["paths"]["/health"]["get"]["security"] = []
            app.openapi_schema = schema
        return app.openapi_schema

    # FastAPI's documented way to extend the schema is to replace the app's openapi method.
    app.openapi = openapi  # type: ignore[method-assign]
