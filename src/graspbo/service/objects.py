"""The geometry of a catalogue object as the simulator settles it on the table."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspbo.service.errors import InvalidInputError


@dataclass(frozen=True)
class ObjectGeometry:
    """Bounding box, centre and radius of a settled object, world frame, metres."""

    bounds_lower: tuple[float, ...]
    bounds_upper: tuple[float, ...]
    center: tuple[float, ...]
    torque_scale: float


def catalogue_geometry(name: str, *, ycb_dir: str | Path | None = None) -> ObjectGeometry:
    """Settle the catalogue object ``name`` in the simulator and measure it.

    Only catalogue names are accepted (never paths: a client must not make the server read
    files of its choosing).

    Raises
    ------
    InvalidInputError
        For a name that is not in the catalogue.
    """
    from graspbo.sim import SimExecutor
    from graspbo.sim.objects.catalogue import catalogue_names
    from graspbo.world import ObjectSpec, WorldSpec, build_world

    names = catalogue_names()
    if name not in names:
        raise InvalidInputError(
            ("body", "object"), f"unknown object {name!r}; catalogue names: {', '.join(names)} "
            "(or give bounds and center instead)"
        )
    world = WorldSpec(ObjectSpec(name, ycb_dir=None if ycb_dir is None else str(ycb_dir)))
    executor = build_world(world)
    try:
        assert isinstance(executor, SimExecutor)  # an unperturbed world: the simulator's own
        lower, upper = executor.object_bounds
        return ObjectGeometry(
            bounds_lower=tuple(float(v) for v in lower),
            bounds_upper=tuple(float(v) for v in upper),
            center=tuple(float(v) for v in executor.object_center),
            torque_scale=float(executor.torque_scale),
        )
    finally:
        executor.close()
