"""The user's graspbo cache directory, in a module that imports only the standard library.

Low in the layers so that every package that caches files may import it: the simulation
(generated URDFs, V-HACD decompositions, metric references, capability maps), the YCB fetcher
(the fetched meshes) and the dashboard (trial pictures).
"""

from __future__ import annotations

import os
from pathlib import Path

#: Environment variable overriding the cache directory.
CACHE_ENV = "GRASPBO_CACHE_DIR"


def cache_dir() -> Path:
    """The cache directory: ``$GRASPBO_CACHE_DIR``, else ``$XDG_CACHE_HOME/graspbo``, else
    ``~/.cache/graspbo``. Created when missing."""
    override = os.environ.get(CACHE_ENV)
    if override:
        path = Path(override).expanduser()
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        path = Path(base) / "graspbo"
    path.mkdir(parents=True, exist_ok=True)
    return path
