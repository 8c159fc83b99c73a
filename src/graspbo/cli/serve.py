"""``graspbo serve`` (the study service for real robots), ``graspbo ask`` / ``graspbo tell`` (its
client for robots driven from shell scripts: JSON in, JSON out) and ``graspbo status`` (a study
at a glance, led by its answer)."""

from __future__ import annotations

import json
import stat
import sys
from contextlib import ExitStack
from pathlib import Path
from typing import Any, Literal, TextIO

import typer
from rich.table import Table

from graspbo.cli.app import app, fail
from graspbo.cli.listening import is_loopback, listen, run_until_stopped
from graspbo.cli.optimize import STORE_ENV
from graspbo.cli.tables import print_table

#: Environment variables ``ask`` and ``tell`` read the server address and token file from.
URL_ENV = "GRASPBO_URL"
TOKEN_FILE_ENV = "GRASPBO_TOKEN_FILE"

#: Where ``graspbo serve`` listens by default.
DEFAULT_URL = "http://127.0.0.1:8765"

#: Shortest accepted bearer token: 16 characters of a random token carry at least 80 bits.
MIN_TOKEN_LENGTH = 16

_TOKEN_HELP = ("File holding the bearer token (make one with: python -c 'import secrets; "
               "print(secrets.token_urlsafe(32))' > token.txt; chmod 600 token.txt).")
_URL = typer.Option(DEFAULT_URL, "--url", envvar=URL_ENV, help="Address of the study server.")
_TOKEN_FILE = typer.Option(..., "--token-file", envvar=TOKEN_FILE_ENV, help=_TOKEN_HELP)


def _token(path: Path) -> str:
    from graspbo.robot.client import read_token

    try:
        return read_token(path)
    except ValueError as error:
        raise fail(str(error)) from None


@app.command("serve")
def serve(
    store: Path = typer.Option(Path("runs.db"), envvar=STORE_ENV, help="Run store (SQLite)."),
    host: str = typer.Option("127.0.0.1", help="Address to bind; loopback unless you say so."),
    port: int = typer.Option(8765, min=0, max=65535, help="Port (0 picks a free one)."),
    token_file: Path = typer.Option(..., "--token-file", help=_TOKEN_HELP),
    max_body: int = typer.Option(256 * 1024, "--max-body", min=1024,
                                 help="Largest request body accepted, bytes."),
    ycb_dir: Path | None = typer.Option(None, envvar="GRASPBO_YCB_DIR",
                                        help="YCB models for studies created by object name."),
    dashboard: bool = typer.Option(False, "--dashboard",
                                   help="Also serve the web dashboard at /dashboard/ (its data "
                                        "behind the token)."),
    log: str | None = typer.Option(None, "--log",
                                   help="Access log (a line per request: method, path, status, "
                                        "duration): a file, or '-' for standard error; default "
                                        "<store>-access.log beside the store."),
) -> None:
    """Serve the ask/tell HTTP API over a run store for robots (Ctrl-C or SIGTERM stops it,
    after the requests in flight are answered, with exit code 0)."""
    from graspbo.service import missing_service_packages

    missing = missing_service_packages()
    if missing:
        raise fail(f"the HTTP service needs {', '.join(missing)}: install graspbo[service]")
    token = _token(token_file)
    if len(token) < MIN_TOKEN_LENGTH:
        raise fail(f"the token in {token_file} has {len(token)} characters; use at least "
                   f"{MIN_TOKEN_LENGTH}")
    if token_file.stat().st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        typer.echo(f"graspbo: warning: {token_file} is readable by other users "
                   f"(chmod 600 {token_file})", err=True)
    from graspbo.service import StudyService
    from graspbo.service.access_log import AccessLog
    from graspbo.service.app import create_app
    from graspbo.store import StoreError

    try:
        service = StudyService(store)
    except StoreError as error:
        raise fail(str(error)) from None
    if dashboard:
        from graspbo.dashboard import DEFAULT_PREFIX, mount, public_paths

        application = create_app(service, token=token, max_body=max_body, ycb_dir=ycb_dir,
                                 open_paths=public_paths(DEFAULT_PREFIX))
        mount(application, store, DEFAULT_PREFIX)
    else:
        application = create_app(service, token=token, max_body=max_body, ycb_dir=ycb_dir)
    if not is_loopback(host):
        typer.echo(f"graspbo: warning: serving on {host}, reachable from other machines; "
                   "use TLS in front of it on an untrusted network", err=True)
    log_path = store.with_name(f"{store.stem}-access.log") if log is None else Path(log)
    with ExitStack() as stack:
        stream = sys.stderr if log == "-" else stack.enter_context(_open_log(log_path))
        application.add_middleware(AccessLog, stream=stream)
        sock = listen(host, port)
        bound = sock.getsockname()[1]
        shown = f"[{host}]" if ":" in host else host
        where = "standard error" if log == "-" else str(log_path)
        typer.echo(f"graspbo: serving the studies of {store} at http://{shown}:{bound} "
                   f"(access log: {where}; Ctrl-C stops)", err=True)
        if dashboard:
            typer.echo(f"graspbo: dashboard at http://{shown}:{bound}{DEFAULT_PREFIX}/ (it "
                       "asks for the token once per browser tab)", err=True)
        sys.stderr.flush()
        run_until_stopped(application, sock)


def _open_log(path: Path) -> TextIO:
    """``path`` opened for appending lines (created with its folder when missing)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return path.open("a", encoding="utf-8", buffering=1)
    except OSError as error:
        raise fail(f"cannot open the access log {path}: {error}") from None


def _client(url: str, token_file: Path) -> Any:
    from graspbo.robot.client import Client

    try:
        return Client(url, token=_token(token_file))
    except ImportError as error:
        raise fail(str(error)) from None


def _reply(function: Any, *args: Any, **kwargs: Any) -> Any:
    """The server's reply to ``function(*args, **kwargs)``, a client method; an error is one
    line (exit 2 for the caller's mistakes and an unreachable server, 1 for the server's)."""
    from graspbo.robot.client import NonFiniteError, ServiceCallError

    try:
        return function(*args, **kwargs)
    except NonFiniteError as error:  # NaN or infinity in a told field: refused before sending
        raise fail(str(error)) from None
    except ServiceCallError as error:  # status 0: no server there (a wrong --url)
        bad_input = error.status == 0 or 400 <= error.status < 500
        raise fail(" ".join(str(error).split()), code=2 if bad_input else 1) from None


def _call(function: Any, *args: Any, **kwargs: Any) -> None:
    typer.echo(json.dumps(_reply(function, *args, **kwargs), sort_keys=True))


@app.command("ask")
def ask(
    study: str = typer.Argument(..., help="Study name."),
    url: str = _URL,
    token_file: Path = _TOKEN_FILE,
    reissue: bool = typer.Option(False, "--reissue",
                                 help="Hand out the pending trial asked longest ago again."),
) -> None:
    """Ask the server for the next trial; print it as JSON (trial id, pose, x)."""
    with _client(url, token_file) as client:
        _call(client.ask, study, reissue=reissue)


@app.command("tell")
def tell(
    study: str = typer.Argument(..., help="Study name."),
    trial: int = typer.Argument(..., min=0, help="Trial id from graspbo ask."),
    url: str = _URL,
    token_file: Path = _TOKEN_FILE,
    y: float | None = typer.Option(None, "--y", help="A ready objective value."),
    report: Path | None = typer.Option(
        None, "--report", help="JSON file of the robot report ('-' reads standard input)."),
    seconds: float | None = typer.Option(None, "--seconds", min=0.0,
                                         help="Robot time of the trial."),
) -> None:
    """Tell the server a trial's result (a robot report or a ready y); print its reply."""
    if (y is None) == (report is None):
        raise fail("give exactly one of --y and --report")
    body = None
    if report is not None:
        try:
            text = sys.stdin.read() if str(report) == "-" else report.read_text(encoding="utf-8")
            body = json.loads(text)
        except (OSError, ValueError) as error:
            raise fail(f"cannot read the report {report}: {error}") from None
        if not isinstance(body, dict):
            raise fail(f"the report {report} must be a JSON object")
    with _client(url, token_file) as client:
        _call(client.tell, study, trial, report=body, y=y, seconds=seconds)


@app.command("status")
def status(
    study: str = typer.Argument(..., help="Study name."),
    url: str = _URL,
    token_file: Path = _TOKEN_FILE,
    output_format: Literal["table", "json"] = typer.Option("table", "--format",
                                                          help="Table or JSON."),
) -> None:
    """A study at a glance: its answer (the grasp to execute: trial, pose, y, lifts), the
    best-y trial, progress and pending trials."""
    with _client(url, token_file) as client:
        reply = _reply(client.status, study)
    if output_format == "json":
        typer.echo(json.dumps(reply, sort_keys=True))
        return
    print_table(_status_table(reply))


def _status_table(status: dict[str, Any]) -> Table:
    """The table of ``graspbo status``: the answer's rows first, then the best-y trial."""
    from graspbo.optimize.robustness import INTERVAL_LEVEL

    table = Table(title=f"study {status['name']}: {status['n_told']} of {status['n_trials']} "
                        f"trials told, {status['status']}", show_header=False)
    table.add_column("quantity", style="bold")
    table.add_column("value")
    answer = status["answer"]
    if answer is None:
        table.add_row("answer", "none yet (no trial told)")
    else:
        how = ("robustness check" if answer["source"] == "robustness_check"
               else "best y; a study has no robustness check")
        table.add_row("answer", f"trial #{answer['trial']} ({how}), y {answer['y']:.4f}, "
                                f"{answer['phase']}")
        if answer["lifts"] is not None:
            low, high = answer["lift_rate_interval"]
            table.add_row("  lifts", f"{answer['lifts']} of {answer['attempts']} (lift rate "
                                     f"{100 * low:.0f}-{100 * high:.0f} % at "
                                     f"{100 * INTERVAL_LEVEL:.0f} %)")
        pose = answer["pose"]
        table.add_row("  position", ", ".join(f"{v:.4f}" for v in pose["position"]) + " m")
        table.add_row("  quaternion", ", ".join(f"{v:.4f}" for v in pose["quaternion"])
                      + " (x, y, z, w)")
        table.add_row("  params", ", ".join(f"{k}={v:.4f}" for k, v in pose["params"].items()))
        best = answer["best_y"]
        table.add_row("best y", f"trial #{best['trial']}, y {best['y']:.4f}, {best['phase']}")
    pending = ", ".join(f"trial {row['trial']} (handed out again in {row['reissue_in']:.0f} s)"
                        for row in status["pending"])
    table.add_row("pending", pending or "none")
    return table
