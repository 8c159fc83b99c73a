"""URDF text from its elements: the one place that writes URDF XML, for the hand and objects.

Each function returns one element as a string. Numbers are written with ``digits`` significant
digits (``%g``), angles with ``angle_digits``; a document is :func:`robot` of its links and
joints, each element of a link on its own line.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def numbers(values: Iterable[float], digits: int = 6) -> str:
    """Space-separated numbers with ``digits`` significant digits."""
    return " ".join(f"{value:.{digits}g}" for value in values)


def origin(xyz: Sequence[float], rpy: Sequence[float] | None = None, *, digits: int = 6,
           angle_digits: int = 9) -> str:
    """An ``<origin>``: position (metres) and optional roll-pitch-yaw (radians)."""
    angles = "" if rpy is None else f' rpy="{numbers(rpy, angle_digits)}"'
    return f'<origin xyz="{numbers(xyz, digits)}"{angles}/>'


def box(size: Sequence[float], *, digits: int = 6) -> str:
    """A box ``<geometry>`` of edge lengths ``size`` (metres)."""
    return f'<geometry><box size="{numbers(size, digits)}"/></geometry>'


def cylinder(radius: float, length: float, *, digits: int = 6) -> str:
    """A cylinder ``<geometry>`` along its local z axis."""
    return (f'<geometry><cylinder radius="{radius:.{digits}g}" length="{length:.{digits}g}"/>'
            "</geometry>")


def mesh(filename: object) -> str:
    """A mesh ``<geometry>`` of a file path."""
    return f'<geometry><mesh filename="{filename}"/></geometry>'


def material(name: str, rgba: str) -> str:
    """A named ``<material>`` of an ``"r g b a"`` colour."""
    return f'<material name="{name}"><color rgba="{rgba}"/></material>'


def inertial(mass: float, diagonal: Sequence[float],
             center: Sequence[float] | None = None) -> str:
    """An ``<inertial>``: mass (kg), principal inertias ``(ixx, iyy, izz)`` and centre of mass."""
    ixx, iyy, izz = diagonal
    where = "" if center is None else origin(center)
    return (f'<inertial>{where}<mass value="{mass:.6g}"/>'
            f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
            "</inertial>")


def visual(shape: str, colour: str = "") -> str:
    """A ``<visual>`` of an origin and geometry (``shape``) and an optional material."""
    return f"<visual>{shape}{colour}</visual>"


def collision(shape: str) -> str:
    """A ``<collision>`` of an origin and geometry."""
    return f"<collision>{shape}</collision>"


def contact(lateral_friction: float) -> str:
    """A ``<contact>`` with a lateral friction coefficient."""
    return f'<contact><lateral_friction value="{lateral_friction:.6g}"/></contact>'


def link(name: str, elements: Iterable[str]) -> str:
    """A ``<link>`` holding ``elements``, one a line."""
    body = "".join(f"    {element}\n" for element in elements)
    return f'  <link name="{name}">\n{body}  </link>\n'


def revolute_joint(name: str, parent: str, child: str, xyz: Sequence[float],
                   rpy: Sequence[float], axis: Sequence[float], limits: tuple[float, float],
                   effort: float, velocity: float) -> str:
    """A revolute ``<joint>``: its frame in the parent link, axis, range (radians), limits."""
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/><child link="{child}"/>\n'
        f"    {origin(xyz, rpy)}\n"
        f'    <axis xyz="{numbers(axis)}"/>\n'
        f'    <limit lower="{limits[0]:.6g}" upper="{limits[1]:.6g}" effort="{effort:.6g}" '
        f'velocity="{velocity:.6g}"/>\n'
        "  </joint>\n"
    )


def robot(name: str, parts: Iterable[str]) -> str:
    """A URDF document of links and joints."""
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{"".join(parts)}</robot>\n'
