"""``graspbo ycb fetch|list``: download the paper's YCB objects and check what is stored."""

from __future__ import annotations

import difflib
from pathlib import Path

import typer

from graspbo.cli.app import app, command_app, fail
from graspbo.ycb import DEFAULT_BASE_URL, MIRROR_ENV, YcbObject
from graspbo.ycb.fetch import TIMEOUT

ycb_app = command_app(help="Download the paper's YCB objects and check them.")
app.add_typer(ycb_app, name="ycb")

_DEST = typer.Option(None, "--dest", help="YCB directory (default: ycb/ in the graspbo cache).")


def _root(dest: Path | None) -> Path:
    from graspbo.ycb import fetch_dir

    return fetch_dir() if dest is None else dest.expanduser()


@ycb_app.command("fetch")
def fetch(
    objects: list[str] | None = typer.Argument(
        None, help="Objects to fetch (default: the paper's five)."),
    dest: Path | None = _DEST,
    all_objects: bool = typer.Option(False, "--all", help="Every object the manifest holds."),
    mirror: str = typer.Option(DEFAULT_BASE_URL, "--mirror", envvar=MIRROR_ENV,
                               help="Base URL serving the sources' repository/commit/path."),
) -> None:
    """Download YCB objects from their pinned sources, verify every file and store them.

    Files go where the catalogue finds them; licence and citation lines end the output.
    """
    from graspbo.ycb import OBJECTS, FetchError

    if objects and all_objects:
        raise fail("give object names or --all, not both")
    unknown = [name for name in objects or () if name not in OBJECTS]
    if unknown:
        guess = difflib.get_close_matches(unknown[0], OBJECTS, n=1)
        meant = f" (did you mean {guess[0]!r}?)" if guess else ""
        raise fail(f"unknown YCB object {unknown[0]!r}{meant}: give one of {', '.join(OBJECTS)}")
    chosen = [OBJECTS[name] for name in dict.fromkeys(objects)] if objects else [
        obj for obj in OBJECTS.values() if obj.paper or all_objects]
    root = _root(dest)
    total = sum(obj.size for obj in chosen) / 1e6
    typer.echo(f"fetching {len(chosen)} YCB objects ({total:.1f} MB) into {root} from {mirror}")
    try:
        fetch_and_report(chosen, root, mirror)
    except FetchError as error:
        raise fail(str(error)) from None


def fetch_and_report(chosen: list[YcbObject], root: Path, mirror: str,
                     timeout: float = TIMEOUT) -> None:
    """Fetch the ``chosen`` objects into ``root`` from ``mirror``, printing a line per object,
    then the licences of what was fetched and the papers to cite.

    Parameters
    ----------
    chosen : list of YcbObject
        The objects, in the order they are fetched.
    root : Path
        The YCB directory.
    mirror : str
        Base URL of the sources.
    timeout : float
        Socket timeout, seconds (default :data:`graspbo.ycb.fetch.TIMEOUT`).

    Raises
    ------
    FetchError
        From :func:`graspbo.ycb.fetch_object`: the objects fetched before it stay fetched.
    """
    from graspbo.ycb import fetch_object
    from graspbo.ycb.manifest import CITATION, DATA_LICENCE

    for obj in chosen:
        written = fetch_object(obj, root, mirror, timeout)
        done = f"{written} files fetched and verified" if written else "already present, verified"
        typer.echo(f"  {obj.name}: {done} ({root / obj.folder})")
    for source in dict.fromkeys(obj.source for obj in chosen):
        names = ", ".join(obj.name for obj in chosen if obj.source == source)
        typer.echo(f"licence: {names}: files of {source.repo}@{source.commit[:7]}, "
                   f"{source.licence} (see {root / source.notices[0].path})")
    typer.echo(f"licence: meshes: {DATA_LICENCE}")
    typer.echo(f"cite: {CITATION}")


@ycb_app.command("list")
def list_objects(dest: Path | None = _DEST) -> None:
    """Which YCB objects a directory holds, where, and whether each file verifies."""
    from graspbo.ycb import OBJECTS, object_status

    root = _root(dest)
    typer.echo(f"YCB directory: {root}")
    for obj in OBJECTS.values():
        status = object_status(obj, root)
        line = (f"  {obj.name:<18} {obj.ycb_id:<6} {status.state:<10} "
                f"{status.verified}/{len(obj.files)} files verify  {root / obj.folder}")
        if status.modified:
            line += f"  (differs: {', '.join(status.modified)})"
        typer.echo(line)
