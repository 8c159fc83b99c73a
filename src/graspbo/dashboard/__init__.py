"""A live web dashboard of a run store: runs, studies and campaigns, read-only.

``graspbo dashboard --store runs.db`` serves it on its own; ``graspbo serve --dashboard`` mounts
it under ``/dashboard`` behind the service's bearer token. Needs the ``service`` extra
(FastAPI, uvicorn). The charts are Apache ECharts 6.1.0, vendored from the npm package
``echarts`` (``dist/echarts.min.js``, Apache-2.0; its LICENSE and NOTICE beside it in
``static/``), so no page loads anything from the network.
"""

from graspbo.dashboard.app import DEFAULT_PREFIX, create_app, mount, public_paths

__all__ = ["DEFAULT_PREFIX", "create_app", "mount", "public_paths"]
