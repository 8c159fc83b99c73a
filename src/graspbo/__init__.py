"""graspbo: robust robotic grasps of unknown objects by Bayesian optimization.

Subpackages, from the bottom layer up: :mod:`graspbo.bo` (the Bayesian optimization engine),
:mod:`graspbo.grasp` (contacts, wrench spaces, quality metrics), :mod:`graspbo.sim` (the
PyBullet grasp simulation). ``graspbo.bo`` and ``graspbo.grasp`` never import PyBullet.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("graspbo")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

__all__ = ["__version__"]
