"""The folder of files a run keeps next to its store: where it is, and how it follows a rename or
a deletion of the run.

A run with a user-given name (:func:`graspbo.store.names.check_run_name`) keeps its pictures
and summary in ``<store stem>-files/<run>`` beside the store (``runs.db`` ->
``runs-files/<run>``); runs the tool names below it (``<run>/robustness``) have no folder.
"""

from __future__ import annotations

import secrets
import shutil
from pathlib import Path

from graspbo.store.errors import RunExistsError, StoreError
from graspbo.store.names import check_run_name


def files_root(store: Path) -> Path:
    """The folder next to the store ``store`` that holds its runs' files (``runs-files``)."""
    return store.parent / f"{store.stem}-files"


def files_dir(store: Path, run: str) -> Path:
    """Where the run ``run`` of the store ``store`` keeps its pictures and summary: a folder
    next to the store (``runs.db`` -> ``runs-files/<run>``).

    Raises
    ------
    ValueError
        ``run`` is not a safe single path component (:func:`graspbo.store.names.check_run_name`).
    """
    return files_root(store) / check_run_name(run)


def existing_files_dir(store: Path, run: str) -> Path | None:
    """The folder of the run ``run`` when it has one on disk, else ``None``."""
    try:
        folder = files_dir(store, run)
    except ValueError:  # a name the tool gave (``<run>/robustness``): never a folder
        return None
    return folder if folder.is_dir() else None


def check_files_free(store: Path, run: str) -> None:
    """Refuse a new name ``run`` whose folder exists already (left by another run).

    Raises
    ------
    RunExistsError
        ``runs-files/<run>`` exists.
    """
    folder = files_dir(store, run)
    if folder.exists():
        raise RunExistsError(f"the folder {folder} exists already; move it away or choose "
                             "another name")


def move_files(store: Path, old: str, new: str) -> None:
    """Move the folder of the run ``old`` (if it has one) to the folder of ``new``.

    Raises
    ------
    StoreError
        The file system refused the move (nothing was moved).
    """
    folder = existing_files_dir(store, old)
    if folder is None:
        return
    try:
        folder.rename(files_dir(store, new))
    except OSError as error:
        raise StoreError(f"cannot move {folder}: {error.strerror or error}") from None


def set_files_aside(store: Path, run: str) -> Path | None:
    """Rename the folder of the run ``run`` (if it has one) to a hidden name beside it, to be
    removed by :func:`remove_files` once the run's deletion is committed; return that name.

    Raises
    ------
    StoreError
        The file system refused the rename (nothing was moved).
    """
    folder = existing_files_dir(store, run)
    if folder is None:
        return None
    aside = folder.with_name(f".deleted-{run}-{secrets.token_hex(4)}")
    try:
        folder.rename(aside)
    except OSError as error:
        raise StoreError(f"cannot remove {folder}: {error.strerror or error}") from None
    return aside


def restore_files(store: Path, run: str, aside: Path | None) -> None:
    """Put a folder set aside by :func:`set_files_aside` back (its deletion was not committed)."""
    if aside is not None:
        aside.rename(files_dir(store, run))


def remove_files(aside: Path | None) -> None:
    """Remove a folder set aside by :func:`set_files_aside`."""
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)


__all__ = [
    "check_files_free",
    "existing_files_dir",
    "files_dir",
    "files_root",
    "move_files",
    "remove_files",
    "restore_files",
    "set_files_aside",
]
