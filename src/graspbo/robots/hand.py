"""A hand read from a robot description: what the simulation needs of any hand.

:class:`DescribedHand` answers the same questions as the generated CLASH's
:class:`graspbo.sim.hand.spec.HandSpec` (joints and their order, fingers and their pads, the
closing law's stiffness, efforts, inertias and postures, the palm frame, the finger length),
from a :class:`~graspbo.robots.description.RobotDescription`. Its URDF is the hand's subtree of
the description's URDF, written once per description into the cache; an engine loads it with
its fixed links merged into their moving parents, so body link ``j`` is hand joint ``j``'s
child, as on the generated hand.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.files import atomic_write
from graspbo.robots.description import HandJoint, JointCoupling, JointDrive, RobotDescription
from graspbo.robots.urdf_tree import RobotDescriptionError, UrdfJoint, UrdfTree


@dataclass(frozen=True, eq=False)
class DescribedHand:
    """A hand of a robot description, in the form the simulation reads a hand.

    Build one with :meth:`from_description`. Link indices are those of the loaded body: -1 the
    palm (the hand's root link), ``j`` the child of hand joint ``j``.

    Attributes
    ----------
    name : str
        The robot's name.
    urdf : Path
        The hand's own URDF (the description's subtree, meshes by absolute path).
    joint_names, link_names : tuple of str
        The moving joints in body order and the links they carry.
    kinds : tuple of str
        ``"revolute"``, ``"prismatic"`` or ``"continuous"`` per joint.
    lower_limits, upper_limits, preshape_angles, target_angles : ndarray
        Joint limits and the open and closed postures, shape (n_joints,).
    joint_stiffness_nominal, effort_limits, inertias : ndarray
        Spring stiffness, effort limit and the inertia (or mass, for a prismatic joint) each
        joint moves, shape (n_joints,); a coupled joint has no spring and no effort of its own
        (0), and the joint it follows moves its inertia too (times the ratio squared).
    couplings : tuple of (int, int, float, float)
        Every coupled joint: its index, the index of the driven joint it follows, the ratio
        and the offset (``q_j = ratio q_i + offset``), held by the engine.
    finger_of_joint : tuple of int
        The finger each joint moves.
    distal_links : tuple of int
        The pad link of every finger.
    pad_frames : tuple of ndarray or None
        Every finger's taxel patch frame in its pad link (None: the hand has no taxels).
    pad_length : float
        The shortest pad's patch length, metres.
    palm : ndarray, shape (4, 4)
        The palm frame in the root link's frame.
    """

    name: str
    urdf: Path
    joint_names: tuple[str, ...]
    link_names: tuple[str, ...]
    kinds: tuple[str, ...]
    lower_limits: np.ndarray
    upper_limits: np.ndarray
    preshape_angles: np.ndarray
    target_angles: np.ndarray
    joint_stiffness_nominal: np.ndarray
    effort_limits: np.ndarray
    inertias: np.ndarray
    finger_of_joint: tuple[int, ...]
    distal_links: tuple[int, ...]
    pad_frames: tuple[np.ndarray, ...] | None
    pad_length: float
    palm: np.ndarray
    couplings: tuple[tuple[int, int, float, float], ...]
    finger_length: float
    closing_speed: float
    damping_ratio: float
    lateral_friction: float
    base_max_force: float
    #: The described stiffnesses are the nominal; a pose's stiffness scales them.
    stiffness: float = 1.0
    #: Edge of the cells a pad's contact is reported in, metres: one contact per pad and
    #: cell, so a flat pad pressed along a line or a patch resists torsion as it does.
    contact_cell: float = 0.01

    @classmethod
    def from_description(cls, description: RobotDescription) -> DescribedHand:
        """The hand of ``description`` (its URDF part written to the cache).

        Raises
        ------
        RobotDescriptionError
            The description's hand is generated (use its generator), or its URDF part cannot
            be written.
        """
        hand = description.hand
        if hand.generated is not None or hand.root is None or hand.palm is None:
            raise RobotDescriptionError(f"robot {description.name!r}: its hand is generated")
        tree = description.tree()
        links = tree.subtree(hand.root)
        joints = [tree.joints[drive.name] for drive in hand.joints]
        index = {joint.name: j for j, joint in enumerate(joints)}
        postures = _postures(hand.joints, index)
        couplings = tuple((index[c.name], index[c.follows], c.ratio, c.offset)
                          for c in hand.joints if isinstance(c, JointCoupling))
        own_inertias = np.array([_moved_inertia(tree, joint) for joint in joints])
        inertias = own_inertias + hand.armature
        for joint, followed, ratio, _ in couplings:
            inertias[followed] += ratio**2 * inertias[joint]  # the linkage it drives
        finger_of_joint = [0] * len(joints)
        for f, finger in enumerate(hand.fingers):
            for name in finger.joints:
                finger_of_joint[index[name]] = f
        pads, frames = [], []
        for finger in hand.fingers:
            link, offset = _moving_ancestor(tree, finger.pad, hand.root)
            if link == hand.root:
                raise RobotDescriptionError(f"robot {description.name!r}: pad {finger.pad!r} "
                                            "is fixed to the palm")
            pads.append(next(j for j, joint in enumerate(joints) if joint.child == link))
            if finger.pad_frame is not None:
                frames.append(offset @ finger.pad_frame)
        if frames and len(frames) != len(hand.fingers):
            raise RobotDescriptionError(f"robot {description.name!r}: give every finger a "
                                        "pad_frame, or none")
        return cls(
            name=description.name,
            urdf=write_urdf_part(tree, links, description, "hand"),
            joint_names=tuple(joint.name for joint in joints),
            link_names=tuple(joint.child for joint in joints),
            kinds=tuple(joint.kind for joint in joints),
            lower_limits=np.array([_bound(j.lower, -np.pi) for j in joints]),
            upper_limits=np.array([_bound(j.upper, np.pi) for j in joints]),
            preshape_angles=postures[0],
            target_angles=postures[1],
            joint_stiffness_nominal=np.array([
                drive.stiffness if isinstance(drive, JointDrive) else 0.0
                for drive in hand.joints]),
            effort_limits=np.array([drive.limit if isinstance(drive, JointDrive) else 0.0
                                    for drive in hand.joints]),
            inertias=inertias,
            finger_of_joint=tuple(finger_of_joint),
            distal_links=tuple(pads),
            pad_frames=tuple(frames) if frames else None,
            pad_length=min(finger.pad_length for finger in hand.fingers),
            palm=hand.palm,
            couplings=couplings,
            finger_length=hand.finger_length,
            closing_speed=hand.closing_speed,
            damping_ratio=hand.damping_ratio,
            lateral_friction=hand.lateral_friction,
            base_max_force=hand.hold_force,
        )

    # ------------------------------------------------------------------ what a hand answers
    @property
    def n_joints(self) -> int:
        """Number of hand joints."""
        return len(self.joint_names)

    @property
    def n_fingers(self) -> int:
        """Number of fingers."""
        return len(self.distal_links)

    @property
    def palm_size(self) -> tuple[float, float, float]:
        """Not a box: the palm's depth is its frame's offset along the root's z."""
        return (0.0, 0.0, float(self.palm[2, 3]))

    @property
    def has_taxels(self) -> bool:
        """Whether every pad carries a taxel patch (the description gives patch frames)."""
        return self.pad_frames is not None

    #: A described pad's patch frame has its origin on the pad's face.
    pad_face = 0.0

    @property
    def patch_radius(self) -> float:
        """Effective radius of the patch each contact stands for, metres: a cell's inscribed
        disc pressed uniformly (``2 a / 3`` for ``a = contact_cell / 2``), so a flat pad's
        contact is a soft finger (:attr:`graspbo.grasp.contact.Contact.patch_radius`)."""
        return self.contact_cell / 3.0

    @property
    def joint_strength(self) -> np.ndarray:
        """Per-joint multipliers of :attr:`stiffness`: the described stiffnesses."""
        return self.joint_stiffness_nominal

    @property
    def joint_error_scale(self) -> np.ndarray:
        """What one radian of joint error is on each joint: 1 on a revolute joint, the finger
        length (metres: the arc at the fingertip) on a prismatic one."""
        return np.array([self.finger_length if kind == "prismatic" else 1.0
                         for kind in self.kinds])

    @property
    def open_reach(self) -> float:
        """How far beyond the palm the open hand reaches along the palm normal, metres: the
        described ``finger_length`` (docs/robots.md: the distance from the palm frame to the
        fingertips)."""
        return self.finger_length

    @property
    def revolute(self) -> tuple[bool, ...]:
        """Whether each joint turns (its error turns the contact normals too)."""
        return tuple(kind != "prismatic" for kind in self.kinds)

    @property
    def driven_joints(self) -> tuple[int, ...]:
        """The joints with a drive of their own (not following another), in body order."""
        coupled = {joint for joint, *_ in self.couplings}
        return tuple(j for j in range(self.n_joints) if j not in coupled)

    @property
    def joint_coupling(self) -> np.ndarray:
        """How every joint moves with the driven ones, ``dq / dq_driven``, shape (n_joints,
        n_driven): the identity's columns of the driven joints, a coupled joint's row its
        ratio in the column of the joint it follows."""
        driven = list(self.driven_joints)
        matrix = np.zeros((self.n_joints, len(driven)))
        matrix[driven, range(len(driven))] = 1.0
        for joint, followed, ratio, _ in self.couplings:
            matrix[joint, driven.index(followed)] = ratio
        return matrix

    def joint_stiffness(self, stiffness: float | None) -> np.ndarray:
        """Per-joint spring stiffness for a pose's ``stiffness`` (a multiplier of the
        described ones; ``None``: 1)."""
        return (self.stiffness if stiffness is None else stiffness) * self.joint_strength

    def joint_inertias(self) -> np.ndarray:
        """Inertia (kg·m², or kg on a prismatic joint) each joint moves, with the armature."""
        return self.inertias

    def link_finger(self, link_index: int) -> int | None:
        """Finger of a body link index (``None`` for the palm, -1)."""
        return None if link_index < 0 else self.finger_of_joint[link_index]

    def link_name(self, link_index: int) -> str:
        """Name of a body link index (-1 is the palm)."""
        return "palm" if link_index < 0 else self.link_names[link_index]

    def __repr__(self) -> str:
        """The identity of the hand in caches (its robot and URDF part)."""
        return f"DescribedHand({self.name!r}, {self.urdf.name!r})"


def _postures(joints: tuple[HandJoint, ...],
              index: dict[str, int]) -> tuple[np.ndarray, np.ndarray]:
    """The open and closed postures of every joint (a coupled one's from its driven joint's)."""
    drives = {joint.name: joint for joint in joints if isinstance(joint, JointDrive)}
    open_, closed = np.zeros(len(joints)), np.zeros(len(joints))
    for joint in joints:
        if isinstance(joint, JointDrive):
            open_[index[joint.name]], closed[index[joint.name]] = joint.open, joint.closed
        else:
            drive = drives[joint.follows]
            open_[index[joint.name]] = joint.ratio * drive.open + joint.offset
            closed[index[joint.name]] = joint.ratio * drive.closed + joint.offset
    return open_, closed


def _bound(value: float | None, default: float) -> float:
    return default if value is None else value


def _moving_ancestor(tree: UrdfTree, link: str, root: str) -> tuple[str, np.ndarray]:
    """The nearest link at or above ``link`` that a moving joint carries (or the root), and
    ``link``'s frame in it: where an engine merging fixed links puts ``link``."""
    frame = np.eye(4)
    while link != root:
        joint = tree.parent_joint(link)
        if joint is None or joint.moving:
            break
        frame = joint.origin @ frame
        link = joint.parent
    return link, frame


def _moved_inertia(tree: UrdfTree, joint: UrdfJoint) -> float:
    """The mass (prismatic) or the inertia about the axis (revolute) a joint moves."""
    mass, centre, inertia = tree.moved_mass(joint)
    if joint.kind == "prismatic":
        return mass
    axis = joint.axis
    about_joint = inertia + mass * (centre @ centre * np.eye(3) - np.outer(centre, centre))
    return float(axis @ about_joint @ axis)


def write_urdf_part(tree: UrdfTree, links: list[str], description: RobotDescription,
                    role: str) -> Path:
    """The URDF part of ``links`` (the first its root) of a description's ``tree``, written to
    the cache once per text as ``<robot>-<hash>-<role>.urdf`` (``role``: ``"hand"``, ``"arm"``).

    The part names its meshes by absolute path, so it is keyed by its own text, not by the
    description's files alone: the same files installed elsewhere (a new virtual environment,
    another checkout) give another part, never a cached one whose meshes are gone.

    Raises
    ------
    RobotDescriptionError
        The part cannot be written.
    """
    text = tree.part_urdf(links, f"{description.name}_{role}")
    key = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = cache_dir() / "robots" / f"{description.name}-{key}-{role}.urdf"
    if not path.is_file():
        try:
            atomic_write(path, text)
        except OSError as error:
            raise RobotDescriptionError(f"cannot write {path}: {error}") from None
    return path


__all__ = ["DescribedHand", "write_urdf_part"]
