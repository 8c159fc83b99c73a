"""A ``graspbo dashboard`` in its own process, for scripts and benchmarks that drive it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

#: The address in the line ``graspbo dashboard`` prints on stderr when it is ready.
READY = re.compile(r"at (http://\S+/) ")


def start_dashboard(store: Path) -> tuple[subprocess.Popen[str], str]:
    """Start ``graspbo dashboard`` on a free loopback port; the process and its address.

    Raises
    ------
    RuntimeError
        When the process does not report an address (its first stderr line says why).
    """
    process = subprocess.Popen(
        [sys.executable, "-m", "graspbo", "dashboard", "--store", str(store), "--port", "0"],
        stderr=subprocess.PIPE, text=True)
    assert process.stderr is not None
    line = process.stderr.readline()
    found = READY.search(line)
    if found is None:
        process.kill()
        raise RuntimeError(f"graspbo dashboard did not start: {line.strip()}")
    return process, found.group(1)


__all__ = ["READY", "start_dashboard"]
