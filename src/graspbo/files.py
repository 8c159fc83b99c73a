"""Atomic file writes: readers see the old file or the whole new one, never a part.

The data goes to a temporary file with a unique name in the target's directory (so that parallel
workers writing the same target never share one), which then replaces the target in one
``os.replace``. The temporary file is created with mode ``0o666`` less the umask, like a file
``open(path, "w")`` creates.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO


@contextlib.contextmanager
def atomic_writer(path: str | Path) -> Iterator[BinaryIO]:
    """A binary stream whose contents replace ``path`` when the block ends without an error.

    Parameters
    ----------
    path : str or Path
        The target; its directory is created when missing.

    Yields
    ------
    BinaryIO
        The temporary file, open for writing. If the block raises, it is removed and the
        target is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        temporary = path.with_name(f".{path.name}.{secrets.token_hex(8)}.tmp")
        try:
            descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        break
    try:
        with os.fdopen(descriptor, "wb") as stream:
            yield stream
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write text (UTF-8) or bytes to ``path`` atomically; return the path.

    Parameters
    ----------
    path : str or Path
        The target; its directory is created when missing.
    data : str or bytes
        The whole new contents.

    Returns
    -------
    Path
    """
    with atomic_writer(path) as stream:
        stream.write(data.encode() if isinstance(data, str) else data)
    return Path(path)
