"""Object catalogue and loading."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pybullet as p


@dataclass(frozen=True)
class ObjectModel:
    """An object ready to load: a URDF and where it came from.

    Parameters
    ----------
    name : str
        Catalogue name or file stem.
    urdf : Path
        URDF to load (possibly one generated in the cache).
    source : str
        Where the geometry comes from (file path, "pybullet_data", "built-in approximation").
    approximation : bool
        True when the geometry is a built-in stand-in, not the real object's mesh.
    """

    name: str
    urdf: Path
    source: str
    approximation: bool = False

    def load(self, client: int, position: tuple[float, float, float],
             orientation: tuple[float, float, float, float]) -> int:
        """Load the object into a client; return its body id."""
        return p.loadURDF(str(self.urdf), list(position), list(orientation),
                          physicsClientId=client)
