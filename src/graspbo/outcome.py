"""Plain data exchanged between the layers: the pose to execute and what executing it produced.

A simulator executor and a real robot's adapter both turn a :class:`GraspPose` into a
:class:`GraspOutcome`; the evaluation functions in :mod:`graspbo.objective` score the outcome and
never ask who produced it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from graspbo.grasp.contact import Contact
from graspbo.validation import finite_array

Sensing = Literal["ideal", "tactile"]
#: Where an object rests: its base frame (the URDF's inertial frame, at the centre of mass) as
#: x, y, z metres and a unit quaternion x, y, z, w, world frame.
RestPose = tuple[float, float, float, float, float, float, float]

#: Why an executed pose did not count as feasible (Q_c = 0), or why a physics run ended early.
INFEASIBLE_REASONS = (
    "outside_capability_map",
    "no_ik",
    "workbench_collision",
    "self_collision",
    "arm_collision",
    "approach_collision",
)
FAILURE_REASONS = ("physics_nan", "object_lost", "step_budget")


@dataclass(frozen=True, eq=False)
class GraspPose:
    """A palm pose to execute, in the world frame.

    Parameters
    ----------
    position : array_like, shape (3,)
        Palm origin, metres.
    orientation : array_like, shape (4,)
        Palm orientation as a unit quaternion ``(x, y, z, w)`` (PyBullet's order); the palm
        normal, along which the fingers close, is the palm frame's +z axis.
    stiffness : float or None
        Finger joint stiffness in N·m/rad for this grasp; ``None`` keeps the hand's default.
    params : dict
        The optimized parameters this pose was decoded from (for records only).
    """

    position: np.ndarray
    orientation: np.ndarray
    stiffness: float | None = None
    params: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", finite_array(self.position, (3,), "position"))
        quaternion = np.array(self.orientation, dtype=float)
        norm = float(np.linalg.norm(quaternion)) if quaternion.shape == (4,) else 0.0
        if quaternion.shape != (4,) or not np.isfinite(norm) or norm < 1e-9:
            raise ValueError("orientation must be a non-zero quaternion (x, y, z, w)")
        unit = finite_array(quaternion / norm, (4,), "orientation")
        object.__setattr__(self, "orientation", unit)
        if self.stiffness is not None and not (np.isfinite(self.stiffness) and self.stiffness > 0):
            raise ValueError(f"stiffness must be positive, got {self.stiffness}")


@dataclass(frozen=True)
class LiftResult:
    """Result of raising the grasped object and holding it.

    Parameters
    ----------
    success : bool
        The object stayed off the table and in the hand for the whole hold.
    rise : float
        Height gained by the object's centre of mass at the end of the hold, metres.
    slip : float
        Motion of the object relative to the palm during lift and hold, metres.
    reason : str or None
        Why the lift failed (``"dropped"``, ``"touched_table"``, ``"not_grasped"``, a physics
        failure...), ``None`` on success.
    """

    success: bool
    rise: float
    slip: float
    reason: str | None = None


@dataclass(frozen=True)
class TransportResult:
    """Result of carrying the lifted object (:mod:`graspbo.sim.transport`).

    Parameters
    ----------
    success : bool
        The object stayed in the hand, off the table, and neither moved nor turned in the palm
        frame beyond the test's limits.
    slip : float
        Motion of the object's centre of mass in the palm frame during the carry, metres.
    turn : float
        Rotation of the object in the palm frame during the carry, radians.
    reason : str or None
        Why the transport failed (``"dropped"``, ``"slipped"``, ``"turned"``,
        ``"transport_unreachable"`` for a path the arm cannot follow, the lift's reason when the
        lift failed, a physics failure...), ``None`` on success.
    lift : LiftResult or None
        The lift that preceded the carry (``None`` when there was none).
    heading : float or None
        The carry's move, turned about the vertical from the stated direction, radians: 0
        for the stated path, another of :data:`graspbo.sim.transport.CARRY_HEADINGS` where an
        arm could not follow it; ``None`` when no carry was made.
    wrist_sense : float or None
        ``1.0`` when the wrist turned in the stated sense, ``-1.0`` the opposite; ``None``
        when no carry was made.
    """

    success: bool
    slip: float
    turn: float
    reason: str | None = None
    lift: LiftResult | None = None
    heading: float | None = None
    wrist_sense: float | None = None

    @property
    def lifted(self) -> bool:
        """Whether the lift before the carry held (carried or not)."""
        return self.lift is not None and self.lift.success


@dataclass(frozen=True, eq=False)
class GraspOutcome:
    """What executing one grasp pose produced.

    Parameters
    ----------
    feasible : bool
        The pose passed the feasibility gate (reachable, IK found, no workbench or self
        collision); Q_c of the paper. A free-floating hand is feasible unless it touches the table.
    infeasible_reason : str or None
        One of :data:`INFEASIBLE_REASONS` when ``feasible`` is false.
    colliding_links : tuple of str
        Hand links penetrating the object at the pose, before closing (``n_j = len``); the
        hand is closed and its contacts recorded all the same.
    true_contacts : tuple of Contact
        Fingertip contacts after closing, as the simulator (or an ideal sensor) reports them.
    tactile_contacts : tuple of Contact
        Fingertip contacts reconstructed from the taxel readings.
    sensing : {"ideal", "tactile"}
        Which of the two contact lists :attr:`contacts` returns, the one the metrics score.
    true_jacobian, tactile_jacobian : ndarray, shape (3k, n_q) or None
        Position Jacobians of the contact points w.r.t. the finger joints, world frame, rows
        aligned with the matching contact list (three rows per contact).
    all_contacts : tuple of Contact
        Every hand-object contact after closing (palm and proximal links included).
    joint_coupling : ndarray, shape (n_q, n_driven) or None
        How the joints move with the driven ones when some follow others (a linkage, a
        ``<mimic>``): the hand Jacobian the metrics see is the contact Jacobian times it.
        ``None``: every joint is driven.
    joint_angles : ndarray, shape (n_q,)
        Finger joint angles after closing, radians.
    taxels : ndarray, shape (n_fingers, 4, 4, 3) or None
        Tactile readings (x, y shear and z normal per taxel, newtons).
    true_contact_points, tactile_contact_points : int or None
        Fingertip contact points as a tactile fingertip counts them: the taxels whose normal
        reading is above the contact threshold, from noise-free readings of the true contacts
        and from the sensed readings. ``None`` when the producer has no taxels; then
        :attr:`n_fingertip_contacts` counts the contacts instead.
    object_center : ndarray, shape (3,)
        Object centre of mass at the time of the contacts, world frame.
    torque_scale : float
        Characteristic length used to scale torques (the object's maximum radius), metres.
    object_displacement : float
        Motion of the object's centre of mass while closing, metres.
    lift : LiftResult or None
        Present when a lift test was run.
    transport : TransportResult or None
        Present when a transport test was run (after the lift).
    failure : str or None
        One of :data:`FAILURE_REASONS` when the physics run ended early.
    wall_time : float
        Seconds spent producing this outcome.
    """

    feasible: bool
    infeasible_reason: str | None = None
    colliding_links: tuple[str, ...] = ()
    true_contacts: tuple[Contact, ...] = ()
    tactile_contacts: tuple[Contact, ...] = ()
    sensing: Sensing = "ideal"
    true_jacobian: np.ndarray | None = None
    tactile_jacobian: np.ndarray | None = None
    all_contacts: tuple[Contact, ...] = ()
    joint_coupling: np.ndarray | None = None
    joint_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))
    taxels: np.ndarray | None = None
    true_contact_points: int | None = None
    tactile_contact_points: int | None = None
    object_center: np.ndarray = field(default_factory=lambda: np.zeros(3))
    torque_scale: float = 0.1
    object_displacement: float = 0.0
    lift: LiftResult | None = None
    transport: TransportResult | None = None
    failure: str | None = None
    wall_time: float = 0.0

    def __post_init__(self) -> None:
        if self.sensing not in ("ideal", "tactile"):
            raise ValueError(f"sensing must be 'ideal' or 'tactile', got {self.sensing!r}")
        if not self.feasible and self.infeasible_reason is None:
            raise ValueError("an infeasible outcome needs an infeasible_reason")
        if self.failure is not None and self.failure not in FAILURE_REASONS:
            raise ValueError(f"unknown failure {self.failure!r}; expected one of {FAILURE_REASONS}")
        if not (np.isfinite(self.torque_scale) and self.torque_scale > 0):
            raise ValueError(f"torque_scale must be positive, got {self.torque_scale}")

    @property
    def contacts(self) -> tuple[Contact, ...]:
        """The fingertip contacts the metrics score, per :attr:`sensing`."""
        return self.true_contacts if self.sensing == "ideal" else self.tactile_contacts

    @property
    def hand_jacobian(self) -> np.ndarray | None:
        """The contact Jacobian aligned with :attr:`contacts`, w.r.t. the driven joints."""
        jacobian = self.true_jacobian if self.sensing == "ideal" else self.tactile_jacobian
        if jacobian is None or self.joint_coupling is None:
            return jacobian
        return jacobian @ self.joint_coupling

    @property
    def n_colliding_links(self) -> int:
        """``n_j`` of the paper: hand links in collision with the object at the pose."""
        return len(self.colliding_links)

    @property
    def n_fingertip_contacts(self) -> int:
        """``n_c`` of the paper: the number of contact points at the fingertips.

        A tactile fingertip reports a contact point per taxel in contact, so with taxel readings
        this is the count of active taxels (per :attr:`sensing`); without them, the number of
        fingertip contacts. A firm three-finger grasp activates 15-25 of the 48 taxels, so the
        Contact Reward spans the same range (0 to ~0.9) as the Approximation Reward, as the
        paper intends for guiding the search toward more contact.
        """
        points = (self.true_contact_points if self.sensing == "ideal"
                  else self.tactile_contact_points)
        return len(self.contacts) if points is None else points
