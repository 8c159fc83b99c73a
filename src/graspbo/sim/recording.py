"""What a closed hand's contacts and taxels say, and the typed outcomes of one execution.

:func:`record_contacts` reads the contacts averaged over the settled steps into a
:class:`ContactRecord` (ground truth, taxel readings and the contacts rebuilt from them);
:class:`OutcomeBuilder` turns the ways an execution can end into :class:`GraspOutcome` s.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field

import numpy as np

from graspbo.grasp.contact import Contact
from graspbo.outcome import GraspOutcome, GraspPose, LiftResult, Sensing
from graspbo.sim.contacts import ContactAccumulator, contact_jacobian
from graspbo.sim.hand_body import HandBody
from graspbo.sim.tactile import TactileSensor


def pose_seed(seed: int, pose: GraspPose, *words: int) -> np.random.SeedSequence:
    """Seed of the random draws of one execution of ``pose``: a function of ``seed``, the pose
    and ``words`` only, so a pose gives the same draws whenever and in whatever order it runs."""
    data = np.concatenate([pose.position, pose.orientation,
                           [np.nan if pose.stiffness is None else pose.stiffness]])
    digest = hashlib.sha256(np.ascontiguousarray(data, dtype=np.float64).tobytes()).digest()
    pose_words = np.frombuffer(digest[:16], dtype=np.uint32).tolist()
    return np.random.SeedSequence([seed, *words, *pose_words])


@dataclass(frozen=True, eq=False)
class ContactRecord:
    """The contacts of a closed grasp, as the simulator and as the taxels report them."""

    true_contacts: tuple[Contact, ...]
    tactile_contacts: tuple[Contact, ...]
    all_contacts: tuple[Contact, ...]
    true_jacobian: np.ndarray | None
    tactile_jacobian: np.ndarray | None
    taxels: np.ndarray | None
    true_contact_points: int | None
    tactile_contact_points: int | None


def record_contacts(hand: HandBody, tactile: TactileSensor, accumulator: ContactAccumulator,
                    rng: np.random.Generator) -> ContactRecord:
    """Read the accumulated contacts of a closed hand and what its taxels sense of them (a
    hand without taxels senses nothing: no readings, and ``n_c`` counts its contacts)."""
    true_contacts = accumulator.contacts(hand, hand.spec.distal_links)
    all_contacts = accumulator.contacts(hand)
    if not tactile.sensing:
        return ContactRecord(
            true_contacts=tuple(true_contacts), tactile_contacts=(),
            all_contacts=tuple(all_contacts),
            true_jacobian=contact_jacobian(hand, true_contacts), tactile_jacobian=None,
            taxels=None, true_contact_points=None, tactile_contact_points=None)
    ideal = tactile.ideal_readings(hand, accumulator.samples)
    taxels = tactile.sense(ideal, rng)
    tactile_contacts = tactile.contacts(hand, taxels)
    return ContactRecord(
        true_contacts=tuple(true_contacts),
        tactile_contacts=tuple(tactile_contacts),
        all_contacts=tuple(all_contacts),
        true_jacobian=contact_jacobian(hand, true_contacts),
        tactile_jacobian=contact_jacobian(hand, tactile_contacts),
        taxels=taxels,
        true_contact_points=tactile.active_taxels(ideal),
        tactile_contact_points=tactile.active_taxels(taxels),
    )


@dataclass
class OutcomeBuilder:
    """Builds the outcome of one execution; the wall time counts from the builder's creation.

    Parameters
    ----------
    sensing : {"ideal", "tactile"}
        Which contacts the outcome's metrics score.
    torque_scale : float
        The object's maximum radius, metres.
    object_center : ndarray, shape (3,)
        The object's centre of mass at rest (the outcome's centre unless a grasp moved it).
    """

    sensing: Sensing
    torque_scale: float
    object_center: np.ndarray
    start: float = field(default_factory=time.perf_counter)

    def _elapsed(self) -> float:
        return time.perf_counter() - self.start

    def infeasible(self, reason: str) -> GraspOutcome:
        """The pose failed the feasibility gate (Q_c = 0)."""
        return GraspOutcome(feasible=False, infeasible_reason=reason, sensing=self.sensing,
                            object_center=self.object_center, torque_scale=self.torque_scale,
                            wall_time=self._elapsed())

    def failed(self, reason: str) -> GraspOutcome:
        """The physics run ended early (one of the outcome failure reasons)."""
        return GraspOutcome(feasible=True, failure=reason, sensing=self.sensing,
                            object_center=self.object_center, torque_scale=self.torque_scale,
                            wall_time=self._elapsed())

    def grasped(self, record: ContactRecord, *, colliding_links: tuple[str, ...],
                joint_angles: np.ndarray, object_center: np.ndarray,
                object_displacement: float, lift: LiftResult | None,
                joint_coupling: np.ndarray | None = None) -> GraspOutcome:
        """The hand closed on the object (from a pose where ``colliding_links`` penetrated it);
        its contacts, and the lift test when one ran (``joint_coupling``: the hand's
        :attr:`~graspbo.outcome.GraspOutcome.joint_coupling`)."""
        return GraspOutcome(
            feasible=True,
            colliding_links=colliding_links,
            true_contacts=record.true_contacts,
            tactile_contacts=record.tactile_contacts,
            all_contacts=record.all_contacts,
            true_jacobian=record.true_jacobian,
            tactile_jacobian=record.tactile_jacobian,
            joint_coupling=joint_coupling,
            taxels=record.taxels,
            true_contact_points=record.true_contact_points,
            tactile_contact_points=record.tactile_contact_points,
            joint_angles=joint_angles,
            object_center=object_center,
            object_displacement=object_displacement,
            lift=lift,
            sensing=self.sensing,
            torque_scale=self.torque_scale,
            wall_time=self._elapsed(),
        )


__all__ = ["ContactRecord", "OutcomeBuilder", "pose_seed", "record_contacts"]
