"""The cache directory under its former name; it lives in :mod:`graspbo.cache`.

:func:`graspbo.cache.cache_dir` moved below the layers so that :mod:`graspbo.ycb` reaches it
without importing :mod:`graspbo.sim`. This name stays while the docstrings of
``sim.objects.catalogue`` and ``sim.arm.capability_cache`` still cite
``graspbo.sim.cache.cache_dir`` (issue 33); new code imports :mod:`graspbo.cache`.
"""

from __future__ import annotations

from graspbo.cache import CACHE_ENV, cache_dir

__all__ = ["CACHE_ENV", "cache_dir"]
