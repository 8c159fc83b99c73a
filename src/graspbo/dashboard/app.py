"""The dashboard's FastAPI application: three static pages and the endpoints they poll.

Pages (no store data in them): ``/`` (runs, studies and campaigns), ``/run?name=...`` (one
run), ``/campaign?name=...`` (one campaign) and ``/compare?name=...&name=...`` (runs on one
chart), their scripts and the vendored chart library under ``/static/``. Data:
``/api/runs``, ``/api/run?name=...&known=N``, ``/api/campaign?name=...``,
``/api/compare?name=...&campaign=...&group=...``, ``/api/importance?name=...``,
``/api/picture?name=...`` (a run's best grasp), ``/runs/{name}/trials/{index}/picture.png``
(any trial, rendered on demand), and the downloads ``/api/trials.csv?name=...`` and
``/api/summary?name=...``.
Every URL in the pages is relative, so the same application serves at the root
(``graspbo dashboard``) or mounted under a prefix (``graspbo serve --dashboard``), where the
service's bearer token guards the data and the pages send it.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any, TypeVar

from fastapi import FastAPI, Query, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles

from graspbo import __version__
from graspbo.dashboard.answers import AnswerCache
from graspbo.dashboard.campaigns import CampaignCache
from graspbo.dashboard.compare import Grouping, compare_view
from graspbo.dashboard.downloads import summary, trials_csv
from graspbo.dashboard.importance_view import ImportanceCache
from graspbo.dashboard.kinds import campaign_runs
from graspbo.dashboard.listing import overview
from graspbo.dashboard.trial_pictures import PictureUnavailableError, TrialPictures
from graspbo.dashboard.views import BEST_PICTURE, RunCache, encode, picture_path, run_view
from graspbo.store import ReadOnlyRunStore, RunNotFoundError, StoreError, TrialRecord

#: The folder of the pages, their scripts and the vendored chart library.
STATIC_DIR = Path(__file__).resolve().parent / "static"

#: Where ``graspbo serve --dashboard`` mounts the dashboard.
DEFAULT_PREFIX = "/dashboard"

#: The pages, by URL path (relative to the application's root).
PAGES = {"/": "index.html", "/run": "run.html", "/campaign": "campaign.html",
         "/compare": "compare.html"}

T = TypeVar("T")


def _json(text: str) -> Response:
    # JSON text encoded by the views: FastAPI's generic encoder takes seconds on 10,000 trials.
    return Response(text, media_type="application/json", headers={"cache-control": "no-store"})


def create_app(store: str | Path, *, picture_cache: Path | None = None) -> FastAPI:
    """The dashboard of the run store ``store``, which it only reads.

    Parameters
    ----------
    store : str or Path
        An existing run store; opened read-only on every request, so runs written by other
        processes show up at the next poll.
    picture_cache : Path or None
        Folder of the rendered trial pictures; default
        :class:`graspbo.dashboard.trial_pictures.TrialPictures`'s, in the user's cache.

    Raises
    ------
    graspbo.store.StoreError
        ``store`` is not a readable graspbo run store.
    """
    path = Path(store)
    ReadOnlyRunStore(path).close()
    cache = RunCache()
    answers = AnswerCache()
    importance = ImportanceCache()
    campaigns = CampaignCache()
    pictures = TrialPictures(path, picture_cache)
    app = FastAPI(title="graspbo dashboard", version=__version__, docs_url=None,
                  redoc_url=None, openapi_url=None)

    def read(function: Callable[[ReadOnlyRunStore], T]) -> T:
        """``function`` of a fresh read-only store, tried once more when a checkpoint of a
        writer that started after the store was opened ``immutable`` disturbed the read."""
        try:
            with ReadOnlyRunStore(path) as reader:
                return function(reader)
        except sqlite3.DatabaseError:
            pass
        with ReadOnlyRunStore(path) as reader:
            try:
                return function(reader)
            except sqlite3.DatabaseError as error:
                raise StoreError(f"cannot read run store {path}: {error}") from None

    @app.exception_handler(StoreError)
    async def _on_store(_: Request, error: StoreError) -> JSONResponse:
        status = 404 if isinstance(error, RunNotFoundError) else 503
        return JSONResponse(status_code=status, content={"detail": str(error)})

    @app.exception_handler(PictureUnavailableError)
    async def _on_picture(_: Request, error: PictureUnavailableError) -> JSONResponse:
        return JSONResponse(status_code=404, content={"detail": f"no picture: {error}"})

    for route, page in PAGES.items():
        app.add_api_route(route, _page(STATIC_DIR / page), methods=["GET"],
                          include_in_schema=False)

    @app.get("/api/runs")
    def runs() -> Response:
        """Every run and campaign of the store with its state and best y."""
        return _json(encode(read(lambda reader: overview(reader, cache, answers))))

    @app.get("/api/run")
    def run(
        name: Annotated[str, Query(min_length=1)],
        known: Annotated[int | None, Query(ge=0, description="trial count the client has")]
        = None,
    ) -> Response:
        """One run; its trials only when the run has other than ``known`` of them."""
        return _json(read(lambda reader: run_view(reader, name, cache, answers, known=known)))

    @app.get("/api/compare")
    def compare(
        name: Annotated[list[str] | None, Query()] = None,
        campaign: Annotated[str | None, Query(description="its optimizations too")] = None,
        group: Annotated[Grouping, Query(description="what puts runs in one band")] = "run",
    ) -> Response:
        """The runs ``name`` and the optimizations of ``campaign`` on one convergence chart,
        grouped by ``group``."""

        def view(reader: ReadOnlyRunStore) -> dict[str, Any]:
            members = campaign_runs(reader, campaign) if campaign else []
            return compare_view(reader, [*(name or []), *members], group)

        return _json(encode(read(view)))

    @app.get("/api/importance")
    def parameter_importance(name: Annotated[str, Query(min_length=1)]) -> Response:
        """Each parameter's share of the variance of the run's y (a GP of its trials)."""
        return _json(read(lambda reader: importance.encoded(reader, reader.get_run(name))))

    @app.get("/api/trials.csv")
    def trials(name: Annotated[list[str], Query(min_length=1)]) -> Response:
        """The trials of the runs ``name`` as CSV."""
        return Response(read(lambda reader: trials_csv(reader, name)), media_type="text/csv",
                        headers={"content-disposition": 'attachment; filename="trials.csv"'})

    @app.get("/api/summary")
    def run_summary(name: Annotated[str, Query(min_length=1)]) -> Response:
        """The run's record, answer, failures and summary in one JSON document."""
        return _json(encode(read(lambda reader: summary(reader, name, answers))))

    @app.get("/api/picture")
    def picture(name: Annotated[str, Query(min_length=1)]) -> Response:
        """The picture of the run's best grasp, from its summary folder."""
        read(lambda reader: reader.get_run(name))
        found = picture_path(path, name)
        if found is None:
            return JSONResponse(status_code=404,
                                content={"detail": f"run {name!r} has no {BEST_PICTURE}"})
        return FileResponse(found, media_type="image/png")

    @app.get("/api/campaign")
    def campaign(name: Annotated[str, Query(min_length=1)]) -> Response:
        """One campaign: its table "ours (paper)", claims and convergence bands."""
        return _json(read(lambda reader: campaigns.encoded(reader, name)))

    @app.get("/runs/{name:path}/trials/{index}/picture.png")
    def trial_picture(name: str, index: int) -> Response:
        """The picture of one trial, rendered by the run's simulator on first request."""
        run = read(lambda reader: reader.get_run(name))

        def trial() -> TrialRecord | None:
            trials = read(lambda reader: reader.trials(name))
            return next((t for t in trials if t.index == index), None)

        return Response(pictures.picture(run, index, trial), media_type="image/png")

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    return app


def _page(file: Path) -> Callable[[], FileResponse]:
    def page() -> FileResponse:
        return FileResponse(file, media_type="text/html")

    return page


def public_paths(prefix: str = DEFAULT_PREFIX) -> frozenset[str]:
    """The URL paths of the dashboard mounted at ``prefix`` that hold no store data: its pages
    and static files, which a browser must load before it can send a bearer token."""
    paths = {prefix, *(prefix + route for route in PAGES)}
    paths |= {f"{prefix}/static/{file.name}" for file in STATIC_DIR.iterdir() if file.is_file()}
    return frozenset(paths)


def mount(app: FastAPI, store: str | Path, prefix: str = DEFAULT_PREFIX) -> None:
    """Serve the dashboard of ``store`` inside ``app`` under ``prefix``.

    The pages and static files of :func:`public_paths` must be let through the application's
    token check; the JSON endpoints stay behind it.
    """
    app.mount(prefix, create_app(store))


__all__ = ["DEFAULT_PREFIX", "STATIC_DIR", "create_app", "mount", "public_paths"]
