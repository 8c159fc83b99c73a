"""The YCB objects of the paper, one command away: ``graspbo ycb fetch`` and ``graspbo ycb list``.

:mod:`graspbo.ycb.manifest` pins the sources, files and sha256 of every object;
:mod:`graspbo.ycb.fetch` downloads, verifies and stores them in the layout the object catalogue
reads (:mod:`graspbo.sim.objects`).
"""

from __future__ import annotations

from graspbo.ycb.fetch import (
    MIRROR_ENV,
    FetchError,
    ObjectStatus,
    default_ycb_dir,
    fetch_dir,
    fetch_object,
    object_status,
)
from graspbo.ycb.manifest import DEFAULT_BASE_URL, OBJECTS, Source, YcbFile, YcbObject

__all__ = [
    "DEFAULT_BASE_URL",
    "MIRROR_ENV",
    "OBJECTS",
    "FetchError",
    "ObjectStatus",
    "Source",
    "YcbFile",
    "YcbObject",
    "default_ycb_dir",
    "fetch_dir",
    "fetch_object",
    "object_status",
]
