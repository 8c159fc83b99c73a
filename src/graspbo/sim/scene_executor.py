"""The executor contract's queries of the settled world, written once over any engine's scene.

:class:`SceneQueries` gives an executor that owns an :class:`~graspbo.sim.engine_scene.EngineScene`
as ``scene`` the object's bounds, centre and torque scale, the hand and its finger length, the
approach distances of the search's prior, the closing sweep of its gate, and the metric
references kept per friction model (computed by the engine's
:meth:`SceneQueries._compute_references`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspbo.grasp.normalization import MetricReferences
from graspbo.outcome import GraspPose, RestPose
from graspbo.sim.closing_sweep import SWEEP_RESOLUTION, closing_path
from graspbo.sim.engine_scene import EngineScene
from graspbo.sim.hand.model import HandModel


class SceneQueries:
    """The settled world's queries of an executor whose world is ``scene``."""

    scene: EngineScene
    _references: dict[tuple[float, int], MetricReferences]

    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World AABB ``(lower, upper)`` of the settled object."""
        return self.scene.object_bounds

    @property
    def object_center(self) -> np.ndarray:
        """Centre of mass of the settled object, world frame, shape (3,)."""
        return self.scene.object_center

    @property
    def object_rest(self) -> RestPose:
        """Where the settled object rests (its centre of mass and base frame orientation)."""
        return self.scene.object_rest

    @property
    def torque_scale(self) -> float:
        """The object's maximum radius (torque scaling of the wrench metrics), metres."""
        return self.scene.torque_scale

    @property
    def hand_spec(self) -> HandModel:
        """The simulated hand."""
        return self.scene.hand_spec

    @property
    def finger_length(self) -> float:
        """Length of a finger, palm to tip, metres (sizes the pose space)."""
        return self.scene.hand_spec.finger_length

    def metric_references(self, mu: float, edges: int) -> MetricReferences:
        """The object's best surface-triple metrics and the hand's uniformity maximum, kept
        per friction model (:meth:`_compute_references`)."""
        key = (float(mu), int(edges))
        if key not in self._references:
            self._references[key] = self._compute_references(mu, edges)
        return self._references[key]

    def _compute_references(self, mu: float, edges: int) -> MetricReferences:
        """The engine's metric references of the scene for a friction model."""
        raise NotImplementedError

    @property
    def open_reach(self) -> float:
        """How far beyond the palm the open fingertips reach along its normal, metres."""
        return self.scene.hand_spec.open_reach

    def surface_distances(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Distance from each palm along its approach axis (palm +z) to the object, metres.

        One batch of ray tests against the settled object, the hand parked; ``inf`` where
        the ray misses it within twice the finger length.
        """
        return self.scene.approach_distances(
            np.array([pose.position for pose in poses]).reshape(-1, 3),
            np.array([pose.orientation for pose in poses]).reshape(-1, 4),
            2.0 * self.finger_length)

    def closing_reaches(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Whether the hand closing freely at each pose comes within
        :data:`~graspbo.sim.closing_sweep.SWEEP_RESOLUTION` of the object, shape (n,) bool:
        a pose where it does not would close on air (:mod:`graspbo.sim.closing_sweep`)."""
        path = closing_path(self.scene.hand_spec)
        return np.array([self.scene.closing_reaches(pose.position, pose.orientation, path,
                                                    SWEEP_RESOLUTION) for pose in poses],
                        dtype=bool)


__all__ = ["SceneQueries"]
