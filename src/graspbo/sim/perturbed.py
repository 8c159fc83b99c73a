"""A perturbed "real" world: the simulator with the sim-to-real gap the paper names.

The paper optimizes grasps in simulation and executes them on a real arm and CLASH hand, where
four things differ from the simulation. :class:`PerturbedExecutor` wraps a simulation executor
(free hand or arm) and adds each of them, with magnitudes set by
:class:`graspbo.world.PerturbationSpec`:

1. **Tactile sensing through the 4x4 taxels, with noise.** The base executor is built with
   ``sensing="tactile"`` and a taxel noise of ``taxel_noise`` newtons, so the metrics see only
   the contacts rebuilt from the noisy taxel readings (one per active fingertip patch).
2. **An unknown friction coefficient.** Before every execution the object's lateral friction is
   set to its nominal value times a factor drawn from ``friction_scale``; the evaluation
   functions keep assuming their nominal coefficient.
3. **Object pose error.** The object really rests displaced by ``(dx, dy)`` (normal, standard
   deviation ``position_error``) and turned by ``dyaw`` about the vertical through its centre of
   mass (standard deviation ``yaw_error``) from where the robot believes it is. Because the table
   is a horizontal plane and gravity is vertical, executing the palm pose ``P`` next to the
   displaced object equals executing ``T^-1 P`` next to the nominal one, where ``T`` is that
   planar displacement; this is how it is simulated. The contacts are then mapped back to the
   robot's frame with ``T`` while the object centre keeps the robot's belief, so the metrics see
   the contacts offset from where the robot thinks the object is. In arm mode the arm's
   reachability is evaluated at ``T^-1 P`` (the one approximation of this equivalence).
4. **Finger joint error from tendon pretension.** The tendon-driven fingers' joint angles are
   only known up to an offset: the reported joint angles get a per-joint normal error of standard
   deviation ``joint_error`` radians, and the contact points computed from them move by the
   first-order kinematic change ``J dq`` (``J`` the contact Jacobian) with their normals turned
   about the finger's joint axes; the pretension also changes the effective finger stiffness by
   a factor drawn from ``stiffness_scale``, which changes how the hand really closes.

Every draw comes from a generator seeded by the world's seed, the commanded pose and an
``attempt`` number, so one pose and attempt always give the same outcome (whatever ran before,
in whichever process), and a repeated attempt at the same pose is a fresh placement of the
object. The wrapped executor's scene is changed through its public methods only (friction, the
finger joint axes).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol, runtime_checkable

import numpy as np

from graspbo.executor import check_each, lift_of
from graspbo.grasp.contact import Contact
from graspbo.grasp.normalization import MetricReferences
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult, RestPose, TransportResult
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.perturbable import PerturbableExecutor
from graspbo.sim.recording import pose_seed
from graspbo.sim.transport import failed_transport, transport_of
from graspbo.transforms import axis_angle, yaw_matrix
from graspbo.world.perturbation import PerturbationSpec


@dataclass(frozen=True)
class Perturbation:
    """The draws of one execution.

    Attributes
    ----------
    offset : ndarray, shape (2,)
        Object position error (dx, dy), metres.
    yaw : float
        Object yaw error, radians.
    friction : float
        The object's lateral friction coefficient during the execution.
    joint_error : ndarray, shape (n_joints,)
        Error of the reported joint angles, radians.
    stiffness_factor : float
        Factor on the commanded finger stiffness.
    """

    offset: np.ndarray
    yaw: float
    friction: float
    joint_error: np.ndarray
    stiffness_factor: float


@runtime_checkable
class CarryingExecutor(Protocol):
    """An executor with the transport test (:class:`graspbo.sim.executor.SimExecutor`)."""

    def execute(self, pose: GraspPose, *, lift: bool = False,
                transport: bool = False) -> GraspOutcome:
        """Execute ``pose``, lifting when asked, lifting and carrying for ``transport``."""
        ...

    def transport(self, pose: GraspPose) -> TransportResult:
        """Execute ``pose``, lift and carry: the transport test's result."""
        ...


class PerturbedExecutor:
    """A simulation executor seen through the sim-to-real gap (see the module docstring).

    Parameters
    ----------
    base : PerturbableExecutor
        A simulation executor of either engine, built with ``sensing="tactile"`` for a world
        sensed through the taxels (:func:`graspbo.world.build_world` builds both from a spec).
        Closed by :meth:`close`.
    spec : PerturbationSpec
        Magnitudes of the perturbations.
    seed : int
        Seed of every draw.
    """

    def __init__(self, base: PerturbableExecutor, spec: PerturbationSpec, *,
                 seed: int) -> None:
        self.base = base
        self.spec = spec
        self.seed = int(seed)
        self.hand_spec = base.hand_spec
        self.nominal_friction = base.scene.nominal_friction
        self._center = np.asarray(base.object_center, dtype=float)

    # ------------------------------------------------------------------ executor interface
    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Where the robot believes the object's bounding box is (the nominal one)."""
        return self.base.object_bounds

    @property
    def object_center(self) -> np.ndarray:
        """Where the robot believes the object's centre of mass is (the nominal one)."""
        return self._center.copy()

    @property
    def object_rest(self) -> RestPose:
        """Where the object rests before a placement error moves it (the nominal pose)."""
        return self.base.object_rest

    @property
    def torque_scale(self) -> float:
        """The object's maximum radius, metres."""
        return self.base.torque_scale

    @property
    def finger_length(self) -> float:
        """Length of the hand's fingers, metres."""
        return self.base.finger_length

    @property
    def open_reach(self) -> float:
        """How far beyond the palm the open fingertips reach, metres."""
        return self.base.open_reach

    def metric_references(self, mu: float, edges: int) -> MetricReferences:
        """The nominal object's references (what the robot believes it grasps)."""
        return self.base.metric_references(mu, edges)

    def check(self, pose: GraspPose) -> str | None:
        """Feasibility of ``pose``'s first attempt, next to where the object really is."""
        return self.base.check(self.simulated_pose(pose, self.draw(pose)))

    def check_many(self, poses: Sequence[GraspPose]) -> list[str | None]:
        """:meth:`check` of every pose, in order."""
        return check_each(self, poses)

    def reachable(self, pose: GraspPose, attempts: Sequence[int]) -> int:
        """At how many of the placements of ``attempts`` the cheap feasibility check accepts
        ``pose``, next to where the object then is (nothing executed): whether the robot can
        still be brought to the grasp when the object is not quite where it is believed."""
        placed = [self.simulated_pose(pose, self.draw(pose, attempt)) for attempt in attempts]
        return sum(reason is None for reason in self.base.check_many(placed))

    def surface_distances(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Approach distances to where the robot believes the object is (the nominal one)."""
        return self.base.surface_distances(poses)

    def __enter__(self) -> PerturbedExecutor:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the wrapped executor."""
        self.base.close()

    def draw(self, pose: GraspPose, attempt: int = 0) -> Perturbation:
        """The perturbation of executing ``pose`` for the ``attempt``-th time (deterministic)."""
        if isinstance(attempt, bool) or int(attempt) != attempt or attempt < 0:
            raise ValueError(f"attempt must be a non-negative integer, got {attempt!r}")
        rng = np.random.default_rng(pose_seed(self.seed, pose, int(attempt)))
        spec = self.spec
        offset = rng.normal(0.0, 1.0, 2) * spec.position_error
        yaw = float(rng.normal(0.0, 1.0) * spec.yaw_error)
        friction = self.nominal_friction * float(rng.uniform(*spec.friction_scale))
        hand = self.hand_spec
        # a coupled joint errs with the joint it follows (one sensor, one drive)
        scale = hand.joint_error_scale[list(hand.driven_joints)]
        joint_error = hand.joint_coupling @ (rng.normal(0.0, 1.0, scale.size) * spec.joint_error
                                             * scale)
        stiffness_factor = float(rng.uniform(*spec.stiffness_scale))
        return Perturbation(offset, yaw, friction, joint_error, stiffness_factor)

    def simulated_pose(self, pose: GraspPose, draw: Perturbation) -> GraspPose:
        """The pose executed next to the nominal object: ``T^-1 P`` with the stiffness error."""
        position, orientation = pose.position, pose.orientation
        # Exactly zero errors leave the pose bit-for-bit unchanged (grasp outcomes are chaotic
        # in the last digits of a pose).
        if draw.yaw != 0.0 or np.any(draw.offset != 0.0):
            rotation = yaw_matrix(-draw.yaw)
            pivot = self._center
            shift = np.array([draw.offset[0], draw.offset[1], 0.0])
            position = rotation @ (pose.position - pivot - shift) + pivot
            turn = p.getQuaternionFromEuler([0.0, 0.0, -draw.yaw])
            orientation = np.array(p.multiplyTransforms([0, 0, 0], turn, [0, 0, 0],
                                                        pose.orientation.tolist())[1])
        stiffness = pose.stiffness
        if draw.stiffness_factor != 1.0:
            nominal = stiffness if stiffness is not None else self.hand_spec.stiffness
            stiffness = nominal * draw.stiffness_factor
        return GraspPose(position=position, orientation=orientation, stiffness=stiffness,
                         params=dict(pose.params))

    def execute(self, pose: GraspPose, *, lift: bool = False, attempt: int = 0,
                transport: bool = False) -> GraspOutcome:
        """Execute ``pose`` in the perturbed world; the outcome in the robot's frame.

        ``transport`` lifts and carries (an engine whose executor has no transport test lifts
        only, and the outcome has no transport).
        """
        draw = self.draw(pose, attempt)
        scene = self.base.scene
        scene.set_friction(draw.friction)
        simulated = self.simulated_pose(pose, draw)
        try:
            if transport and isinstance(self.base, CarryingExecutor):
                outcome = self.base.execute(simulated, transport=True)
            else:
                outcome = self.base.execute(simulated, lift=lift or transport)
            return self._as_measured(outcome, draw)
        finally:
            scene.set_friction(self.nominal_friction)

    def lift(self, pose: GraspPose, *, attempt: int = 0) -> LiftResult:
        """Lift test of ``pose`` in the perturbed world (success: never back on the table)."""
        return lift_of(self.execute(pose, lift=True, attempt=attempt), unreported="collision")

    def transport(self, pose: GraspPose, *, attempt: int = 0) -> TransportResult:
        """Transport test of ``pose`` in the perturbed world: the lift of the same attempt (the
        same draws), then the carry (:mod:`graspbo.sim.transport`)."""
        if not isinstance(self.base, CarryingExecutor):
            return failed_transport(f"{type(self.base).__name__} has no transport test")
        return transport_of(self.execute(pose, transport=True, attempt=attempt))

    def render(self, pose: GraspPose, **kwargs: Any) -> bytes:
        """PNG of the grasp of ``pose``'s first attempt, as it happens in the perturbed world."""
        return self.base.render(self.simulated_pose(pose, self.draw(pose)), **kwargs)

    # ------------------------------------------------------------------ measurement model
    def _measured_contacts(
        self, contacts: tuple[Contact, ...], jacobian: np.ndarray | None, draw: Perturbation,
        frame: tuple[np.ndarray, np.ndarray], axes: dict[int, np.ndarray],
    ) -> tuple[tuple[Contact, ...], np.ndarray | None]:
        rotation, translation = frame
        joints = range(self.hand_spec.n_joints)
        measured = []
        for i, contact in enumerate(contacts):
            position = np.array(contact.position, dtype=float)
            normal = np.array(contact.normal, dtype=float)
            if jacobian is not None and contact.finger is not None:
                position = position + jacobian[3 * i: 3 * i + 3] @ draw.joint_error
                for column, joint in enumerate(joints):
                    if (self.hand_spec.revolute[column]
                            and self.hand_spec.link_finger(joint) == contact.finger):
                        turn = axis_angle(axes[joint], [draw.joint_error[column]])[0]
                        normal = turn @ normal
            measured.append(replace(contact, position=rotation @ position + translation,
                                    normal=rotation @ normal))
        if jacobian is not None:
            blocks = jacobian.reshape(-1, 3, jacobian.shape[1])
            jacobian = np.einsum("ij,kjq->kiq", rotation, blocks).reshape(jacobian.shape)
        return tuple(measured), jacobian

    def _as_measured(self, outcome: GraspOutcome, draw: Perturbation) -> GraspOutcome:
        """Map a nominal-world outcome into the robot's frame through its imperfect senses."""
        rotation = yaw_matrix(draw.yaw)
        pivot = self._center
        shift = np.array([draw.offset[0], draw.offset[1], 0.0])
        translation = pivot + shift - rotation @ pivot
        frame = (rotation, translation)
        needs_axes = outcome.true_contacts or outcome.tactile_contacts
        # Read after the run; a lift only translates the palm, so the axes' directions hold.
        axes = self.base.scene.finger_joint_axes() if needs_axes else {}
        true, true_jacobian = self._measured_contacts(
            outcome.true_contacts, outcome.true_jacobian, draw, frame, axes)
        tactile, tactile_jacobian = self._measured_contacts(
            outcome.tactile_contacts, outcome.tactile_jacobian, draw, frame, axes)
        every = tuple(
            replace(c, position=rotation @ np.asarray(c.position) + translation,
                    normal=rotation @ np.asarray(c.normal))
            for c in outcome.all_contacts
        )
        angles = outcome.joint_angles
        if angles.size == draw.joint_error.size:
            angles = angles + draw.joint_error
        return replace(
            outcome, true_contacts=true, tactile_contacts=tactile, all_contacts=every,
            true_jacobian=true_jacobian, tactile_jacobian=tactile_jacobian, joint_angles=angles,
        )


__all__ = ["CarryingExecutor", "Perturbation", "PerturbedExecutor"]
