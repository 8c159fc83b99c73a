"""The simulated workbench: physics settings, the table, an object settled on it, saved states."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspbo.outcome import RestPose
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.objects.catalogue import ObjectModel
from graspbo.sim.objects.parts import object_parts, rest_placement


@dataclass(frozen=True)
class PhysicsSettings:
    """Engine settings (measured on this hand: 1/240 s with 50 solver iterations held every
    paper object; 10 iterations lost the mug).

    Parameters
    ----------
    time_step : float
        Simulation step, seconds, default 1/240.
    solver_iterations : int
        Constraint solver iterations per step, default 50.
    gravity : float
        Gravitational acceleration along world -z, m/s², default 9.81.
    object_settle_time : float
        Longest time the object is left to come to rest on the table before the first
        evaluation, seconds, default 2.0.
    """

    time_step: float = 1.0 / 240.0
    solver_iterations: int = 50
    gravity: float = 9.81
    object_settle_time: float = 2.0

    def __post_init__(self) -> None:
        if not (0.0 < self.time_step <= 0.01):
            raise ValueError(f"time_step must be in (0, 0.01] s, got {self.time_step}")
        if self.solver_iterations < 1:
            raise ValueError(f"solver_iterations must be >= 1, got {self.solver_iterations}")
        if self.object_settle_time <= 0.0:
            raise ValueError(f"object_settle_time must be positive, got {self.object_settle_time}")

    def steps(self, seconds: float) -> int:
        """Number of steps covering ``seconds`` (at least one)."""
        return max(1, math.ceil(seconds / self.time_step - 1e-9))


@dataclass(frozen=True)
class TableSpec:
    """The table (workbench) the object rests on: a static box.

    Parameters
    ----------
    size : tuple of float
        Box size ``(x, y, thickness)``, metres, default 1.5 x 1.0 x 0.05.
    top_height : float
        World z of the table top, metres, default 0.0.
    center : tuple of float
        World ``(x, y)`` of the table's centre, default the origin.
    lateral_friction : float
        Friction coefficient of the top, default 1.0.
    """

    size: tuple[float, float, float] = (1.5, 1.0, 0.05)
    top_height: float = 0.0
    center: tuple[float, float] = (0.0, 0.0)
    lateral_friction: float = 1.0

    def __post_init__(self) -> None:
        if len(self.size) != 3 or min(self.size) <= 0.0:
            raise ValueError(f"TableSpec.size must be three positive lengths, got {self.size}")


def configure_physics(client: int, settings: PhysicsSettings) -> None:
    """Set step, solver iterations, gravity and deterministic pair ordering on a client.

    Deterministic overlapping pairs make a restored state replay bit-for-bit even when the
    runs before the restore differed.
    """
    p.setPhysicsEngineParameter(
        fixedTimeStep=settings.time_step, numSolverIterations=settings.solver_iterations,
        deterministicOverlappingPairs=1, physicsClientId=client,
    )
    p.setGravity(0.0, 0.0, -settings.gravity, physicsClientId=client)


def create_table(client: int, table: TableSpec) -> int:
    """Create the static table box; return its body id."""
    half = [s / 2.0 for s in table.size]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.75, 0.7, 0.6, 1.0],
                                 physicsClientId=client)
    position = [table.center[0], table.center[1], table.top_height - half[2]]
    body = p.createMultiBody(0.0, shape, visual, position, physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=table.lateral_friction, physicsClientId=client)
    return body


def aabb(client: int, body: int) -> tuple[np.ndarray, np.ndarray]:
    """World AABB of a body's base link, collision margin included."""
    lower, upper = p.getAABB(body, -1, physicsClientId=client)
    return np.array(lower), np.array(upper)


def place_object(client: int, model: ObjectModel, table: TableSpec,
                 xy: tuple[float, float] = (0.0, 0.0), yaw: float = 0.0) -> int:
    """Load an object, its bounding box centred at world ``xy`` and its bottom on the table top.

    The object is not settled here; step the simulation (see :func:`settle_object`).
    """
    orientation = p.getQuaternionFromEuler([0.0, 0.0, yaw])
    body = model.load(client, (xy[0], xy[1], table.top_height + 1.0), orientation)
    lower, upper = aabb(client, body)
    position, _ = p.getBasePositionAndOrientation(body, physicsClientId=client)
    center = (lower + upper) / 2.0
    shifted = [
        position[0] + xy[0] - center[0],
        position[1] + xy[1] - center[1],
        position[2] + table.top_height - lower[2],
    ]
    p.resetBasePositionAndOrientation(body, shifted, orientation, physicsClientId=client)
    return body


def rest_object(client: int, model: ObjectModel, table: TableSpec, rest: RestPose) -> int:
    """Load an object in the pose of ``rest``, its centre of mass above the rest's (x, y) and
    its lowest point on the table top (:func:`graspbo.sim.objects.parts.rest_placement`,
    the placement both engines share: PyBullet's margin-padded AABB would drop it).

    The object is not settled here; step the simulation (see :func:`settle_object`).
    """
    parts = object_parts(model)
    position, rotation = rest_placement(parts, rest, table.top_height)
    orientation = (rest[3], rest[4], rest[5], rest[6])
    body = model.load(client, (rest[0], rest[1], table.top_height + 1.0), orientation)
    base = position + rotation @ parts.center
    p.resetBasePositionAndOrientation(body, base.tolist(), list(orientation),
                                      physicsClientId=client)
    return body


def settle_object(client: int, body: int, settings: PhysicsSettings,
                  speed_tolerance: float = 1e-3) -> float:
    """Step until the body's linear and angular speeds stay below a tolerance for 0.1 s.

    Returns the simulated seconds it took (capped at ``settings.object_settle_time``).
    """
    quiet_needed = settings.steps(0.1)
    quiet = 0
    steps = settings.steps(settings.object_settle_time)
    for step in range(steps):
        p.stepSimulation(physicsClientId=client)
        linear, angular = p.getBaseVelocity(body, physicsClientId=client)
        moving = max(np.linalg.norm(linear), 0.1 * np.linalg.norm(angular)) > speed_tolerance
        quiet = 0 if moving else quiet + 1
        if quiet >= quiet_needed:
            return (step + 1) * settings.time_step
    return steps * settings.time_step


#: Distance (m) between bodies parked apart to drop their contact manifolds before a restore.
FAR_AWAY = 100.0


class SavedState:
    """One saved PyBullet state, restored before every evaluation and removed on close.

    Saving once and reusing the id matters: every ``saveState`` without ``removeState`` leaks
    memory.
    """

    def __init__(self, client: int) -> None:
        self.client = client
        self.state_id: int | None = p.saveState(physicsClientId=client)

    def restore(self) -> None:
        """Restore the saved state (motor commands and constraint targets are not part of it).

        ``restoreState`` keeps the contact manifolds of the last evaluation, whose warm-started
        points then steer the next one: with V-HACD compounds (the mug) the same pose gave
        different outcomes depending on what ran before. Every body is therefore moved apart
        and collision detection run once, which drops all manifolds, before the state (poses
        included) is restored.
        """
        if self.state_id is None:
            raise RuntimeError("the saved state was removed")
        client = self.client
        for index in range(p.getNumBodies(physicsClientId=client)):
            body = p.getBodyUniqueId(index, physicsClientId=client)
            p.resetBasePositionAndOrientation(body, [FAR_AWAY + FAR_AWAY * index, 0.0, 0.0],
                                              [0.0, 0.0, 0.0, 1.0], physicsClientId=client)
        p.performCollisionDetection(physicsClientId=client)
        p.restoreState(stateId=self.state_id, physicsClientId=client)

    def remove(self) -> None:
        """Free the saved state (idempotent)."""
        if self.state_id is not None:
            p.removeState(self.state_id, physicsClientId=self.client)
            self.state_id = None
