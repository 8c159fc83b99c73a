"""The machine and library versions a benchmark ran on."""

from __future__ import annotations

import importlib.metadata
import os
import platform
from pathlib import Path

PACKAGES = ("graspbo", "numpy", "scipy", "pybullet", "torch", "botorch", "gpytorch", "cma",
            "optuna")


def machine_description() -> str:
    """CPU model, core count, load average at the time of the call, Python and OS."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    return (f"{cpu}, {os.cpu_count()} cores (shared), load average {load} at the end, "
            f"Python {platform.python_version()}, {platform.system()} {platform.release()}")


def versions() -> dict[str, str]:
    """Installed versions of the packages that matter (the absent ones omitted)."""
    found = {}
    for name in PACKAGES:
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return found
