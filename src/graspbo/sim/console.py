"""Keep PyBullet's C-level console output off the process's stdout and stderr.

PyBullet prints from C (an import banner, V-HACD progress, a "?" for mesh queries on primitive
shapes), which would break one-line error messages and machine-readable output.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def redirect_fd(fd: int, target: str | os.PathLike[str] = os.devnull) -> Iterator[None]:
    """Send file descriptor ``fd`` (1 stdout, 2 stderr) to the file ``target`` meanwhile."""
    (sys.stdout if fd == 1 else sys.stderr).flush()
    saved = os.dup(fd)
    try:
        with open(target, "wb") as sink:
            os.dup2(sink.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
