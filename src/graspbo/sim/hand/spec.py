"""The CLASH-like three-finger hand: its dimensions, limits and gains.

Pose convention
---------------
The hand's base link is the palm. Its frame (the *palm frame*) has its origin at the centre of
the palm's inner face, the face the fingers rise from:

- +z is the approach direction: the palm normal, pointing from the palm toward the object;
- +x points from the thumb toward the side carrying the two fingers;
- +y completes the right-handed frame (the two fingers sit at y = +/- spacing / 2).

A :class:`graspbo.outcome.GraspPose` gives this frame's origin and orientation in the world
frame. At zero joint angles every finger points along +z; positive joint angles flex it toward
the palm's centre line, negative ones open it outward.

Every finger has the same local geometry: its joint frames are rotated about z so that local +x
points away from the palm's centre, the flexion axis is local -y and the fingertip pad (the
tactile patch) is the distal link's face at local x = -thickness / 2.

Dimensions and masses follow the public CLASH estimates (palm about 90 x 90 mm, phalanges 50
and 45 mm, about 1 kg with electronics); they are estimates, so every one is a field of
:class:`HandSpec`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: Names of the two joints of a finger, proximal first.
PHALANGES = ("proximal", "distal")


@dataclass(frozen=True)
class FingerSpec:
    """Where one finger is mounted on the palm.

    Parameters
    ----------
    name : str
        Prefix of the finger's link and joint names.
    base : tuple of float
        ``(x, y)`` of the proximal joint on the palm's inner face, palm frame, metres.
    strength : float
        Multiplier of the hand's stiffness, damping and torque limit for this finger. The
        thumb opposes two fingers, so it gets 2 by default: with equal torques the pair
        back-drives the thumb and pushes the object away while closing.
    """

    name: str
    base: tuple[float, float]
    strength: float = 1.0

    @property
    def outward(self) -> float:
        """Yaw (radians, about palm z) of the finger's local +x, pointing away from the centre."""
        return 0.0 if self.base[0] >= 0.0 else math.pi


def _default_fingers() -> tuple[FingerSpec, ...]:
    return (
        FingerSpec("finger0", (0.040, 0.0225)),
        FingerSpec("finger1", (0.040, -0.0225)),
        FingerSpec("thumb", (-0.040, 0.0), strength=2.0),
    )


@dataclass(frozen=True)
class HandSpec:
    """Dimensions, masses, limits and closing gains of the hand (SI units).

    Parameters
    ----------
    palm_size : tuple of float
        Palm box ``(x, y, thickness)``, default 90 x 90 x 20 mm.
    palm_mass : float
        Palm mass, default 0.4 kg (CLASH carries its servos in the palm).
    finger_width, finger_thickness : float
        Cross-section of every phalanx, default 25 mm (wide enough for a 4x4 taxel patch) and
        12 mm.
    proximal_length, distal_length : float
        Phalanx lengths, default 50 mm and 45 mm.
    proximal_mass, distal_mass : float
        Phalanx masses, default 30 g and 20 g.
    joint_armature : float
        Inertia the tendon drive reflects onto each flexion joint, kg·m², default 3e-4 (a
        geared servo's rotor seen through its gear ratio is of this order or more). It is
        added to each phalanx's inertia about its flexion axis; it keeps the explicit PD law of
        the closing controller stable at the simulation time step.
    fingers : tuple of FingerSpec
        Finger mounts; default two fingers at x = +40 mm, y = +/-22.5 mm and a thumb at
        x = -40 mm with twice their strength.
    proximal_limits, distal_limits : tuple of float
        Joint ranges in radians, default (-0.6, 1.6) and (-0.1, 1.6).
    preshape : tuple of float
        Open-hand joint angles ``(proximal, distal)`` before closing, default (-0.5, 0.0).
    closing_target : tuple of float
        Joint angles the closing law drives toward, default 1.5 rad on both joints; an object
        stops the fingers before they get there.
    stiffness : float
        Joint stiffness k of the closing law in N·m/rad, default 1.0 (CLASH ranges roughly from
        0.1, soft, to 1.0, stiff). A grasp pose may override it; values up to about 2 were
        checked to settle at the default time step.
    damping_ratio : float
        Damping of the closing law as a fraction of each joint's critical damping (straight
        finger), default 0.5. The damping is explicit, so much more makes the law unstable
        at the default time step (at 0.7 the thumb's joints already oscillate).
    torque_limit : float
        Largest joint torque of a strength-1 finger, N·m, default 0.6 (about 10 N at a
        fingertip); this sets the grasp force.
    closing_speed : float
        Rate at which the closing law's reference moves from the preshape to the target,
        rad/s, default 6.0; a bounded speed keeps the fingers from striking the object.
    lateral_friction : float
        Friction coefficient of every hand link (rubber pads), default 1.0. Bullet multiplies
        it with the object's.
    base_max_force : float
        Force limit of the constraint that holds the palm at its pose, newtons, default 300.
    """

    palm_size: tuple[float, float, float] = (0.09, 0.09, 0.02)
    palm_mass: float = 0.4
    finger_width: float = 0.025
    finger_thickness: float = 0.012
    proximal_length: float = 0.050
    distal_length: float = 0.045
    proximal_mass: float = 0.03
    distal_mass: float = 0.02
    joint_armature: float = 3e-4
    fingers: tuple[FingerSpec, ...] = field(default_factory=_default_fingers)
    proximal_limits: tuple[float, float] = (-0.6, 1.6)
    distal_limits: tuple[float, float] = (-0.1, 1.6)
    preshape: tuple[float, float] = (-0.5, 0.0)
    closing_target: tuple[float, float] = (1.5, 1.5)
    stiffness: float = 1.0
    damping_ratio: float = 0.5
    torque_limit: float = 0.6
    closing_speed: float = 6.0
    lateral_friction: float = 1.0
    base_max_force: float = 300.0

    def __post_init__(self) -> None:
        positive = {
            "palm_mass": self.palm_mass,
            "finger_width": self.finger_width,
            "finger_thickness": self.finger_thickness,
            "proximal_length": self.proximal_length,
            "distal_length": self.distal_length,
            "proximal_mass": self.proximal_mass,
            "distal_mass": self.distal_mass,
            "joint_armature": self.joint_armature,
            "stiffness": self.stiffness,
            "damping_ratio": self.damping_ratio,
            "torque_limit": self.torque_limit,
            "closing_speed": self.closing_speed,
            "base_max_force": self.base_max_force,
        }
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"HandSpec.{name} must be positive, got {value}")
        if len(self.palm_size) != 3 or min(self.palm_size) <= 0.0:
            raise ValueError(
                f"HandSpec.palm_size must be three positive lengths, got {self.palm_size}"
            )
        if self.lateral_friction < 0.0:
            raise ValueError(
                f"HandSpec.lateral_friction must be >= 0, got {self.lateral_friction}"
            )
        if not self.fingers:
            raise ValueError("HandSpec.fingers must name at least one finger")
        if len({finger.name for finger in self.fingers}) != len(self.fingers):
            raise ValueError("HandSpec.fingers must have distinct names")
        for finger in self.fingers:
            if finger.strength <= 0.0:
                raise ValueError(f"finger {finger.name!r} needs a positive strength")
        for index, (low, high) in enumerate((self.proximal_limits, self.distal_limits)):
            phalanx = PHALANGES[index]
            if not low < high:
                raise ValueError(
                    f"HandSpec.{phalanx}_limits must be (low, high), got {(low, high)}"
                )
            named = (("preshape", self.preshape), ("closing_target", self.closing_target))
            for label, values in named:
                if not low <= values[index] <= high:
                    raise ValueError(
                        f"HandSpec.{label} {phalanx} angle {values[index]} is outside the joint "
                        f"range {(low, high)}"
                    )

    @property
    def finger_length(self) -> float:
        """Length of a straight finger (proximal + distal), metres."""
        return self.proximal_length + self.distal_length

    @property
    def open_reach(self) -> float:
        """How far beyond the palm's inner face the fingertips of the open hand reach, along
        the palm normal, metres: a straight finger splayed by the preshape's proximal angle
        and bent by its distal angle (the flexion axes lie in the palm plane). It is below
        :attr:`finger_length` whenever the preshape opens the fingers (at the default -0.5
        rad, 0.0834 of 0.095 m)."""
        proximal, distal = self.preshape
        return (self.proximal_length * math.cos(proximal)
                + self.distal_length * math.cos(proximal + distal))

    @property
    def n_fingers(self) -> int:
        """Number of fingers."""
        return len(self.fingers)

    @property
    def n_joints(self) -> int:
        """Number of finger joints (two per finger)."""
        return 2 * len(self.fingers)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in URDF (and PyBullet joint index) order."""
        return tuple(f"{f.name}_{phalanx}" for f in self.fingers for phalanx in PHALANGES)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Names of the links carried by the joints, same order as :attr:`joint_names`."""
        return self.joint_names

    @property
    def distal_links(self) -> tuple[int, ...]:
        """PyBullet link indices of the fingertips (distal phalanges), one per finger."""
        return tuple(2 * i + 1 for i in range(len(self.fingers)))

    @property
    def lower_limits(self) -> np.ndarray:
        """Joint lower limits, radians, shape (n_joints,)."""
        return np.tile(np.array([self.proximal_limits[0], self.distal_limits[0]]), self.n_fingers)

    @property
    def upper_limits(self) -> np.ndarray:
        """Joint upper limits, radians, shape (n_joints,)."""
        return np.tile(np.array([self.proximal_limits[1], self.distal_limits[1]]), self.n_fingers)

    @property
    def preshape_angles(self) -> np.ndarray:
        """Open-hand joint angles, shape (n_joints,)."""
        return np.tile(np.array(self.preshape, dtype=float), self.n_fingers)

    @property
    def target_angles(self) -> np.ndarray:
        """Closing target joint angles, shape (n_joints,)."""
        return np.tile(np.array(self.closing_target, dtype=float), self.n_fingers)

    @property
    def joint_strength(self) -> np.ndarray:
        """Per-joint strength multipliers (the finger's), shape (n_joints,)."""
        return np.repeat([f.strength for f in self.fingers], 2).astype(float)

    def joint_stiffness(self, stiffness: float | None) -> np.ndarray:
        """Per-joint stiffness, N·m/rad, for a strength-1 finger's ``stiffness`` (``None``:
        :attr:`stiffness`): a finger of strength s gets s times it."""
        return (self.stiffness if stiffness is None else stiffness) * self.joint_strength

    @property
    def effort_limits(self) -> np.ndarray:
        """Per-joint torque limit, N·m: the finger's strength times :attr:`torque_limit`."""
        return self.torque_limit * self.joint_strength

    def joint_inertias(self) -> np.ndarray:
        """Inertia about each flexion axis with the finger straight, kg·m², shape (n_joints,).

        The proximal joint carries both phalanges, the distal joint the distal one; each
        includes the joint armature of every link it moves.
        """
        t, lp, ld = self.finger_thickness, self.proximal_length, self.distal_length
        mp, md, armature = self.proximal_mass, self.distal_mass, self.joint_armature
        own_p = mp * (t * t + lp * lp) / 12.0 + mp * (lp / 2.0) ** 2 + armature
        own_d = md * (t * t + ld * ld) / 12.0 + armature
        distal = own_d + md * (ld / 2.0) ** 2
        proximal = own_p + own_d + md * (lp + ld / 2.0) ** 2
        return np.tile(np.array([proximal, distal]), self.n_fingers)

    @property
    def joint_error_scale(self) -> np.ndarray:
        """What one radian of joint error is on each joint: 1 (every joint turns)."""
        return np.ones(self.n_joints)

    @property
    def revolute(self) -> tuple[bool, ...]:
        """Whether each joint turns: all of CLASH's do."""
        return (True,) * self.n_joints

    #: No joint follows another (a finger's two joints close on springs of their own toward
    #: the tendon's shared reference).
    couplings: tuple[tuple[int, int, float, float], ...] = ()

    @property
    def driven_joints(self) -> tuple[int, ...]:
        """The joints with a drive of their own: all."""
        return tuple(range(self.n_joints))

    @property
    def joint_coupling(self) -> np.ndarray:
        """How every joint moves with the driven ones: the identity, every joint is driven."""
        return np.eye(self.n_joints)

    #: One contact per fingertip link (:meth:`graspbo.sim.contact_average.ContactAverage.
    #: link_contacts`): CLASH's rounded fingertips touch at a point,
    contact_cell = None
    #: a hard finger (:attr:`graspbo.grasp.contact.Contact.patch_radius`).
    patch_radius = 0.0

    #: Every finger's taxel patch frame in its distal link: ``None``, the link's own frame
    #: (:mod:`graspbo.sim.tactile`'s convention is this hand's distal geometry).
    pad_frames = None

    #: Every fingertip carries a taxel patch.
    has_taxels = True

    @property
    def pad_length(self) -> float:
        """Length of the pad a taxel patch lies on (the distal phalanx), metres."""
        return self.distal_length

    @property
    def pad_face(self) -> float:
        """Where the pad's face lies along its patch frame's x (the distal link's), metres."""
        return -self.finger_thickness / 2.0

    def link_finger(self, link_index: int) -> int | None:
        """Finger index of a PyBullet link index (``None`` for the palm, index -1)."""
        return None if link_index < 0 else link_index // 2

    def link_name(self, link_index: int) -> str:
        """Name of a PyBullet link index of the hand (-1 is the palm)."""
        return "palm" if link_index < 0 else self.link_names[link_index]

    def with_changes(self, **changes: object) -> HandSpec:
        """A copy with some fields replaced (validated again)."""
        values = {name: getattr(self, name) for name in self.__dataclass_fields__}
        values.update(changes)
        return HandSpec(**values)  # __post_init__ validates the untyped overrides
