"""``graspbo dashboard``: a live web dashboard of a run store, read-only."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from graspbo.cli.app import app, fail
from graspbo.cli.listening import is_loopback, listen, run_until_stopped
from graspbo.cli.optimize import STORE_ENV

#: Where ``graspbo dashboard`` listens by default (``graspbo serve`` takes 8765).
DEFAULT_PORT = 8766


@app.command("dashboard")
def dashboard(
    store: Path = typer.Option(Path("runs.db"), envvar=STORE_ENV,
                               help="Run store (SQLite); only read, never written."),
    host: str = typer.Option("127.0.0.1", help="Address to bind; loopback unless you say so."),
    port: int = typer.Option(DEFAULT_PORT, min=0, max=65535,
                             help="Port (0 picks a free one)."),
) -> None:
    """Serve a live web dashboard of the store's runs, studies and campaigns (Ctrl-C stops)."""
    from graspbo.service import missing_service_packages

    missing = missing_service_packages()
    if missing:
        raise fail(f"the dashboard needs {', '.join(missing)}: install graspbo[service]")
    from graspbo.dashboard import create_app
    from graspbo.store import StoreError

    try:
        application = create_app(store)
    except StoreError as error:
        raise fail(str(error)) from None
    if not is_loopback(host):
        typer.echo(f"graspbo: warning: the dashboard on {host} shows the store to anyone who "
                   "reaches it, without a token (graspbo serve --dashboard asks for one)",
                   err=True)
    sock = listen(host, port)
    bound = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    typer.echo(f"graspbo: dashboard of {store} at http://{shown}:{bound}/ (Ctrl-C stops)",
               err=True)
    sys.stderr.flush()
    run_until_stopped(application, sock)
