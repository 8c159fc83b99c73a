"""``import graspbo.sim`` is cheap: PyBullet loads with the first module that calls it."""

from __future__ import annotations

import subprocess
import sys

_CHECK = """
import sys
import graspbo.sim
from graspbo.sim.hand.spec import HandSpec
assert "pybullet" not in sys.modules, "import graspbo.sim loaded pybullet"
from graspbo.sim import load_object
assert "pybullet" in sys.modules
"""


def test_importing_the_package_does_not_import_pybullet() -> None:
    result = subprocess.run([sys.executable, "-c", _CHECK], capture_output=True, text=True,
                            check=False)
    assert result.returncode == 0, result.stderr
    assert "pybullet build time" not in result.stderr
