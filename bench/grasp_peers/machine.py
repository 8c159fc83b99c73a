"""The machine and library versions a benchmark ran on."""

from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path

PACKAGES = ("graspbo", "numpy", "scipy", "pybullet", "torch", "botorch", "gpytorch", "cma",
            "optuna")


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_description(load_at_start: tuple[float, float, float] | None = None) -> str:
    """CPU model, core count, load averages (at the start when given, and now), Python, OS."""
    cpu = cpu_model()
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    start = ("" if load_at_start is None else
             "load average " + ", ".join(f"{v:.2f}" for v in load_at_start) + " at the start, ")
    return (f"{cpu}, {os.cpu_count()} cores (shared), {start}{load} at the end, "
            f"Python {platform.python_version()}, {platform.system()} {platform.release()}")


def source_revision(repo: Path = Path(__file__).resolve().parents[2]) -> str | None:
    """The checked-out commit of ``repo`` (short hash, "+ changes" when src/ differs from it)."""
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, check=True,
                                capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=repo,
                               check=True, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return commit + (" + uncommitted changes in src/" if dirty else "")


def versions() -> dict[str, str]:
    """Installed versions of the packages that matter (the absent ones omitted)."""
    found = {}
    revision = source_revision()
    if revision is not None:
        found["source"] = revision
    for name in PACKAGES:
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return found
