"""What the engine-neutral parts of a grasp ask of an engine's scene.

The PyBullet scene (:class:`graspbo.sim.scene.Scene`) and the MuJoCo scene
(:class:`graspbo.engines.mujoco.scene.MujocoScene`) both provide it, so the closing loop
(:mod:`graspbo.sim.closing_loop`), the lift test (:mod:`graspbo.sim.lift_test`) and the
executor's queries (:mod:`graspbo.sim.scene_executor`) are written once over it; the settled
object's queries shared by both scenes are :class:`SettledObject`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

import numpy as np

from graspbo.outcome import RestPose
from graspbo.sim.hand.model import HandModel
from graspbo.sim.physics_fault import PhysicsFault

if TYPE_CHECKING:
    from graspbo.sim.world import TableSpec

class StepClock(Protocol):
    """An engine's time step and how many steps cover a duration."""

    @property
    def time_step(self) -> float:
        """Seconds per step."""
        ...

    def steps(self, seconds: float) -> int:
        """Number of steps covering ``seconds`` (at least one)."""
        ...


class EngineScene(Protocol):
    """The stepping and object queries of a scene with the hand and the settled object."""

    @property
    def physics(self) -> StepClock:
        """The engine's step settings."""
        ...

    @property
    def hand_spec(self) -> HandModel:
        """The simulated hand."""
        ...

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World AABB ``(lower, upper)`` of the settled object."""
        ...

    @property
    def object_center(self) -> np.ndarray:
        """Centre of mass of the settled object, world frame, shape (3,)."""
        ...

    @property
    def object_rest(self) -> RestPose:
        """Where the settled object rests (its centre of mass and base frame orientation)."""
        ...

    @property
    def torque_scale(self) -> float:
        """Largest distance from the centre of mass to the object's surface, metres."""
        ...

    def step(self) -> None:
        """Advance the simulation by one time step."""
        ...

    def object_position(self) -> np.ndarray:
        """The object's current centre of mass, world frame, shape (3,)."""
        ...

    def palm_frame_position(self, world: np.ndarray) -> np.ndarray:
        """A world point in the palm's frame, shape (3,)."""
        ...

    def object_in_palm(self) -> np.ndarray:
        """The object's centre-of-mass frame in the palm's frame, (4, 4)."""
        ...

    def object_touches_table(self) -> bool:
        """True when the object presses on the table."""
        ...

    def object_touches_hand(self) -> bool:
        """True when the object presses on the hand."""
        ...

    def check_physics(self, object_position: np.ndarray, lost_distance: float) -> None:
        """Raise :class:`PhysicsFault` for a non-finite state or an object that was lost."""
        ...

    def approach_distances(self, positions: np.ndarray, orientations: np.ndarray,
                           reach: float) -> np.ndarray:
        """Distance from each position along its palm +z axis to the object's surface."""
        ...

    def closing_reaches(self, position: np.ndarray, orientation: np.ndarray, path: np.ndarray,
                        margin: float) -> bool:
        """True when the hand at the palm pose comes within ``margin`` of the object at some
        posture of ``path`` (kinematic; the scene is restored after)."""
        ...


class SettledObject:
    """The settled object's queries of a scene, from what the scene measured when the object
    came to rest: its box ``_bounds``, its centre of mass ``_rest_position``, its base frame's
    orientation ``_rest_orientation`` (quaternion x, y, z, w), its largest radius
    ``_torque_scale``, with its table ``table_spec``; :meth:`_state_finite` says whether the
    engine's state is finite."""

    table_spec: TableSpec
    _bounds: tuple[np.ndarray, np.ndarray]
    _rest_position: np.ndarray
    _rest_orientation: np.ndarray
    _torque_scale: float

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World AABB ``(lower, upper)`` of the settled object (tight to its surface)."""
        return self._bounds[0].copy(), self._bounds[1].copy()

    @property
    def object_center(self) -> np.ndarray:
        """Centre of mass of the settled object, world frame, shape (3,)."""
        return self._rest_position.copy()

    @property
    def object_rest(self) -> RestPose:
        """Where the settled object rests: its centre of mass and its base frame's orientation
        (the URDF's inertial frame), the pose another engine's world can start from."""
        x, y, z = (float(v) for v in self._rest_position)
        qx, qy, qz, qw = (float(v) for v in self._rest_orientation)
        return (x, y, z, qx, qy, qz, qw)

    @property
    def torque_scale(self) -> float:
        """The object's maximum radius (torque scaling of the wrench metrics), metres."""
        return self._torque_scale

    def _state_finite(self) -> bool:
        """True when the engine's joint state is finite."""
        raise NotImplementedError

    def check_physics(self, object_position: np.ndarray, lost_distance: float) -> None:
        """Raise :class:`PhysicsFault` for a non-finite state or an object that left the table
        (farther than ``lost_distance`` from its rest, or 2 cm below the table top).

        Raises
        ------
        PhysicsFault
            ``"physics_nan"`` or ``"object_lost"``.
        """
        if not np.all(np.isfinite(object_position)) or not self._state_finite():
            raise PhysicsFault("physics_nan")
        if np.linalg.norm(object_position - self._rest_position) > lost_distance:
            raise PhysicsFault("object_lost")
        if object_position[2] < self.table_spec.top_height - 0.02:
            raise PhysicsFault("object_lost")


__all__ = ["EngineScene", "SettledObject", "StepClock"]
