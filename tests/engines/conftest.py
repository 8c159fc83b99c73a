"""Objects of the engine tests: small URDF primitives written once per session."""

from __future__ import annotations

from pathlib import Path

import pytest


def primitive_urdf(directory: Path, name: str, geometry: str, mass: float,
                   friction: float) -> Path:
    """A one-link URDF of a primitive ``geometry`` element, centred on its link frame."""
    path = directory / f"{name}.urdf"
    path.write_text(
        f'<?xml version="1.0"?><robot name="{name}"><link name="base_link">'
        f'<contact><lateral_friction value="{friction}"/></contact>'
        f'<inertial><origin xyz="0 0 0"/><mass value="{mass}"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>'
        f"<visual><geometry>{geometry}</geometry></visual>"
        f"<collision><geometry>{geometry}</geometry></collision></link></robot>")
    return path


@pytest.fixture(scope="session")
def objects(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A 50 x 50 x 80 mm box of 100 g at friction 0.5 and at 0.1, the box of 800 g at 0.5,
    and a 10 mm sphere of 50 g."""
    directory = tmp_path_factory.mktemp("engine_objects")
    box = '<box size="0.05 0.05 0.08"/>'
    return {
        "box": primitive_urdf(directory, "box", box, 0.1, 0.5),
        "slippery_box": primitive_urdf(directory, "slippery_box", box, 0.1, 0.1),
        "heavy_box": primitive_urdf(directory, "heavy_box", box, 0.8, 0.5),
        "sphere": primitive_urdf(directory, "sphere", '<sphere radius="0.01"/>', 0.05, 0.5),
    }
