"""The 7-DoF arm beside the workbench: its mount, inverse kinematics and collision queries.

The arm is PyBullet's KUKA LBR iiwa (``kuka_iiwa/model.urdf`` in ``pybullet_data``), which is
kinematically close to the DLR/KUKA LWR of the paper. It stands on a pedestal beside the
table, its base flush with the table top by default. The hand is mounted on the flange: the
palm frame of :mod:`graspbo.sim.hand.spec` is the flange frame moved along the flange axis by the
flange offset and the palm thickness (the back of the palm lies on the flange face) and turned
about that axis by a mounting yaw. Inverse kinematics therefore targets the *palm* pose.

All poses are homogeneous transforms (4, 4) in the world frame unless stated otherwise.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data

from graspbo.sim.arm.kinematics import SerialChain
from graspbo.sim.bullet import (
    CONTACT_LINK_A,
    JOINT_NAME,
    JOINT_POSITION,
    LINK_FRAME_ORIENTATION,
    LINK_FRAME_POSITION,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.world import TableSpec
from graspbo.transforms import (
    invert_transform,
    matrix_to_quaternion,
    pose_transform,
    rotation_angle,
    rpy_matrix,
    transform,
    wrap_angle,
)

#: The default arm model, resolved inside ``pybullet_data``.
DEFAULT_ARM_URDF = "kuka_iiwa/model.urdf"

#: A comfortable elbow-up configuration of the iiwa, tried first by every IK query (radians).
HOME_CONFIGURATION = (0.0, 0.6, 0.0, -1.4, 0.0, 1.0, 0.0)


class ArmError(ValueError):
    """The arm description or its mount cannot be used."""


def resolve_urdf(name: str | Path) -> Path:
    """An arm URDF path: absolute or relative paths that exist, else a ``pybullet_data`` name."""
    path = Path(name).expanduser()
    if path.is_file():
        return path.resolve()
    bundled = Path(pybullet_data.getDataPath()) / str(name)
    if bundled.is_file():
        return bundled
    raise ArmError(f"arm URDF {name!r} not found (neither a file nor inside pybullet_data)")


@dataclass(frozen=True)
class ArmSpec:
    """The arm, where it stands relative to the workbench, and how IK is run.

    Parameters
    ----------
    urdf : str
        Arm URDF: a path, or a name inside ``pybullet_data``; default ``kuka_iiwa/model.urdf``.
    mount_xy : tuple of float
        Base position relative to the table centre, metres; default ``(0.0, -0.68)``, just off
        the middle of the table's long side (its edge is at y = -0.5).
    mount_height : float
        Base height above the table top, metres; default 0.0 (pedestal flush with the top).
    mount_yaw : float
        Base rotation about world z, radians; default pi/2, so the arm's x axis faces the
        table and the 10 degree gap of joint 1's range points away from it.
    pedestal_size : tuple of float
        Footprint ``(x, y)`` of the pedestal box under the base, metres; default 0.25 x 0.25.
        It reaches 0.6 m below the base and counts as part of the workbench.
    flange_offset : float
        Distance from the last link's frame to the flange face along its axis, metres;
        default 0.045 (measured on the iiwa model's collision mesh).
    hand_yaw : float
        Rotation of the palm frame about the flange axis, radians; default 0.
    ik_restarts : int
        IK attempts from different seeds before a pose counts as unreachable; default 12.
    ik_seed : int
        Seed of the random IK starting configurations; the same seeds are used for every
        query, so IK results never depend on earlier queries. Default 0.
    ik_iterations : int
        Iterations of one PyBullet IK call, default 100.
    ik_rounds : int
        IK calls per seed, each starting where the previous one ended (clipped to the joint
        limits); default 4.
    position_tolerance : float
        Largest accepted palm position error of an IK solution (checked by forward
        kinematics), metres; default 0.005.
    angle_tolerance : float
        Largest accepted palm orientation error, radians; default 3 degrees.
    palm_frame : tuple of float or None
        The palm frame in the last link's frame, as 16 numbers (a (4, 4) transform, row by
        row), for a hand whose mount is not a flange offset plus a palm thickness (a described
        robot's, :mod:`graspbo.sim.robot_parts`); ``None`` (default): :meth:`palm_mount`'s
        offset and yaw.
    home : tuple of float or None
        The configuration every IK query tries first, radians; ``None`` (default): the iiwa's
        elbow-up :data:`HOME_CONFIGURATION`.
    """

    urdf: str = DEFAULT_ARM_URDF
    mount_xy: tuple[float, float] = (0.0, -0.68)
    mount_height: float = 0.0
    mount_yaw: float = math.pi / 2
    pedestal_size: tuple[float, float] = (0.25, 0.25)
    flange_offset: float = 0.045
    hand_yaw: float = 0.0
    ik_restarts: int = 12
    ik_seed: int = 0
    ik_iterations: int = 100
    ik_rounds: int = 4
    position_tolerance: float = 0.005
    angle_tolerance: float = math.radians(3.0)
    palm_frame: tuple[float, ...] | None = None
    home: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if self.ik_restarts < 1:
            raise ArmError(f"ArmSpec.ik_restarts must be >= 1, got {self.ik_restarts}")
        if self.ik_rounds < 1:
            raise ArmError(f"ArmSpec.ik_rounds must be >= 1, got {self.ik_rounds}")
        if self.ik_iterations < 1:
            raise ArmError(f"ArmSpec.ik_iterations must be >= 1, got {self.ik_iterations}")
        if not (self.position_tolerance > 0 and self.angle_tolerance > 0):
            raise ArmError("ArmSpec tolerances must be positive")
        if len(self.pedestal_size) != 2 or min(self.pedestal_size) <= 0:
            raise ArmError(f"ArmSpec.pedestal_size must be two positive lengths, got "
                           f"{self.pedestal_size}")
        if self.flange_offset < 0:
            raise ArmError(f"ArmSpec.flange_offset must be >= 0, got {self.flange_offset}")

    @property
    def urdf_path(self) -> Path:
        """The resolved arm URDF file."""
        return resolve_urdf(self.urdf)

    def base_transform(self, table: TableSpec) -> np.ndarray:
        """World pose of the arm's base link for a table, (4, 4)."""
        position = np.array([
            table.center[0] + self.mount_xy[0],
            table.center[1] + self.mount_xy[1],
            table.top_height + self.mount_height,
        ])
        return transform(rpy_matrix(0.0, 0.0, self.mount_yaw), position)

    def palm_mount(self, palm_thickness: float) -> np.ndarray:
        """Transform from the last link's frame to the palm frame, (4, 4).

        Parameters
        ----------
        palm_thickness : float
            Thickness of the hand's palm, metres (``HandSpec.palm_size[2]``).
        """
        if self.palm_frame is not None:
            return np.array(self.palm_frame, dtype=float).reshape(4, 4)
        if palm_thickness < 0:
            raise ArmError(f"palm thickness must be >= 0, got {palm_thickness}")
        offset = np.array([0.0, 0.0, self.flange_offset + palm_thickness])
        return transform(rpy_matrix(0.0, 0.0, self.hand_yaw), offset)

    def description_hash(self, table: TableSpec, palm_thickness: float) -> str:
        """Hash of what a capability map depends on: the arm file, its mount and the palm mount."""
        digest = hashlib.sha256(self.urdf_path.read_bytes())
        for matrix in (self.base_transform(table), self.palm_mount(palm_thickness)):
            digest.update(np.round(matrix, 9).tobytes())
        return digest.hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class IKSolution:
    """A verified joint configuration for a palm pose.

    ``position_error`` (metres) and ``angle_error`` (radians) are measured by PyBullet's forward
    kinematics of ``q``, which lies inside the joint limits.
    """

    q: np.ndarray
    position_error: float
    angle_error: float


def pose_error(reached: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """Position (metres) and rotation angle (radians) between two poses (4, 4)."""
    position = float(np.linalg.norm(reached[:3, 3] - target[:3, 3]))
    return position, float(rotation_angle(reached[:3, :3], target[:3, :3]))


class Arm:
    """The arm loaded in one PyBullet client, standing on its pedestal.

    Parameters
    ----------
    client : int
        PyBullet physics client id.
    spec : ArmSpec
        The arm and its mount.
    table : TableSpec
        The workbench it stands beside.
    palm_thickness : float
        Palm thickness of the mounted hand, metres (sets the flange-to-palm transform).
    """

    def __init__(self, client: int, spec: ArmSpec, table: TableSpec,
                 palm_thickness: float) -> None:
        self.client = client
        self.spec = spec
        self.chain = SerialChain.from_urdf(spec.urdf_path)
        self.base = spec.base_transform(table)
        self.mount = spec.palm_mount(palm_thickness)
        self.mount_inverse = invert_transform(self.mount)
        self.body = p.loadURDF(
            str(spec.urdf_path), self.base[:3, 3].tolist(),
            matrix_to_quaternion(self.base[:3, :3]).tolist(), useFixedBase=True,
            flags=p.URDF_USE_SELF_COLLISION, physicsClientId=client,
        )
        names = {p.getJointInfo(self.body, j, physicsClientId=client)[JOINT_NAME].decode(): j
                 for j in range(p.getNumJoints(self.body, physicsClientId=client))}
        missing = [name for name in self.chain.joint_names if name not in names]
        if missing:
            raise ArmError(f"joints {missing} of the URDF chain are not in the loaded arm")
        self.joints = [names[name] for name in self.chain.joint_names]
        self.flange_link = self.joints[-1]
        self.lower = self.chain.lower
        self.upper = self.chain.upper
        self.pedestal = self._create_pedestal(table)
        self._seeds = self._make_seeds()
        self._pairs = [(a, b) for a in [-1, *self.joints] for b in self.joints if b > a + 1]

    def _create_pedestal(self, table: TableSpec) -> int:
        height = 0.6
        half = [self.spec.pedestal_size[0] / 2, self.spec.pedestal_size[1] / 2, height / 2]
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        visual = p.createVisualShape(p.GEOM_BOX, halfExtents=half,
                                     rgbaColor=[0.3, 0.3, 0.32, 1.0], physicsClientId=self.client)
        centre = self.base[:3, 3] - np.array([0.0, 0.0, height / 2])
        body = p.createMultiBody(0.0, shape, visual, centre.tolist(), physicsClientId=self.client)
        # The base link stands on the pedestal; that contact is the mount, not a collision.
        p.setCollisionFilterPair(self.body, body, -1, -1, 0, physicsClientId=self.client)
        return body

    def _make_seeds(self) -> np.ndarray:
        rng = np.random.default_rng(self.spec.ik_seed)
        preferred = HOME_CONFIGURATION if self.spec.home is None else self.spec.home
        home = np.clip(np.array(preferred[: self.chain.dof]), self.lower, self.upper)
        if len(home) < self.chain.dof:
            home = np.zeros(self.chain.dof)
        random = rng.uniform(self.lower, self.upper, (self.spec.ik_restarts - 1, self.chain.dof))
        return np.vstack([home, random])

    # --- state -------------------------------------------------------------------------------

    def set_joints(self, q: np.ndarray) -> None:
        """Teleport the arm's joints to ``q`` at rest."""
        for joint, angle in zip(self.joints, q, strict=True):
            p.resetJointState(self.body, joint, float(angle), 0.0, physicsClientId=self.client)

    def joint_angles(self) -> np.ndarray:
        """Current joint angles, radians, shape (dof,)."""
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([state[JOINT_POSITION] for state in states])

    def flange_frame(self) -> np.ndarray:
        """World pose of the last link's frame in the current configuration (PyBullet FK)."""
        state = p.getLinkState(self.body, self.flange_link, computeForwardKinematics=1,
                               physicsClientId=self.client)
        return pose_transform(state[LINK_FRAME_POSITION], state[LINK_FRAME_ORIENTATION])

    def palm_frame(self) -> np.ndarray:
        """World pose of the palm frame in the current configuration (PyBullet FK)."""
        return self.flange_frame() @ self.mount

    def palm_frames(self, q: np.ndarray) -> np.ndarray:
        """World palm poses of joint vectors by NumPy forward kinematics: (n, dof) -> (n, 4, 4)."""
        return self.base @ self.chain.forward(q) @ self.mount

    # --- inverse kinematics ------------------------------------------------------------------

    def solve_ik(self, target: np.ndarray, *, first_seeds: np.ndarray | None = None
                 ) -> IKSolution | None:
        """The first verified configuration of :meth:`ik_solutions`, or ``None``."""
        return next(self.ik_solutions(target, first_seeds=first_seeds), None)

    def ik_solutions(self, target: np.ndarray, *, first_seeds: np.ndarray | None = None
                     ) -> Iterator[IKSolution]:
        """Verified joint configurations placing the palm at ``target``, one per seed that
        converges (a 7-DoF arm has many; a caller can skip the ones that collide).

        Each attempt resets the arm to a seed and runs PyBullet's IK in rounds: first the
        null-space variant (joint limits, ranges, the seed as rest pose), then plain damped
        least squares; after every round the result is wrapped into [-pi, pi) and clipped to
        the joint limits, so the next round starts inside them (PyBullet's IK does not enforce
        limits strictly). A configuration is accepted when forward kinematics puts the palm
        within the spec's tolerances. Seeds are ``first_seeds`` (e.g. a capability map's
        witness), then the home configuration, then the spec's fixed random seeds, so results
        never depend on earlier queries.

        The arm is left in the configuration just yielded (or the last attempt).
        """
        seeds = self._seeds if first_seeds is None else np.vstack(
            [np.atleast_2d(first_seeds), self._seeds])
        yield from self._solutions(target, seeds)

    def track(self, target: np.ndarray, previous: np.ndarray) -> IKSolution | None:
        """The configuration placing the palm at ``target`` that the IK reaches from the
        configuration ``previous`` alone, or ``None``: the next step of a path.

        No other seed is tried: another seed's solution is another branch of the arm's
        redundancy, which the path could not continue without a jump (on the approaches of
        two 70-trial runs, no failed step of the 1,360 was rescued by one).
        """
        return next(self._solutions(target, np.atleast_2d(previous)), None)

    def _solutions(self, target: np.ndarray, seeds: np.ndarray) -> Iterator[IKSolution]:
        """The verified configurations of :meth:`ik_solutions`, from these ``seeds`` in order."""
        flange = target @ self.mount_inverse
        position = flange[:3, 3].tolist()
        orientation = matrix_to_quaternion(flange[:3, :3]).tolist()
        lower, upper = self.lower.tolist(), self.upper.tolist()
        ranges = (self.upper - self.lower).tolist()
        for seed in seeds:
            self.set_joints(np.clip(seed, self.lower, self.upper))
            for round_index in range(self.spec.ik_rounds):
                limits = {} if round_index else {
                    "lowerLimits": lower, "upperLimits": upper, "jointRanges": ranges,
                    "restPoses": seed.tolist(),
                }
                raw = p.calculateInverseKinematics(
                    self.body, self.flange_link, position, orientation,
                    maxNumIterations=self.spec.ik_iterations, residualThreshold=1e-6,
                    physicsClientId=self.client, **limits,
                )
                # PyBullet's IK does not wrap revolute joints itself.
                q = np.clip(wrap_angle(np.array(raw[: self.chain.dof])), self.lower, self.upper)
                self.set_joints(q)
                position_error, angle_error = pose_error(self.palm_frame(), target)
                if (position_error < self.spec.position_tolerance
                        and angle_error < self.spec.angle_tolerance):
                    yield IKSolution(q, position_error, angle_error)
                    break

    # --- collisions --------------------------------------------------------------------------

    def links_touching(self, body: int, *, margin: float = 0.0) -> list[int]:
        """Arm link indices within ``margin`` of (or penetrating) another body."""
        points = p.getClosestPoints(self.body, body, margin, physicsClientId=self.client)
        return sorted({row[CONTACT_LINK_A] for row in points})

    def in_self_collision(self, *, margin: float = 0.0) -> bool:
        """True when two non-adjacent arm links are within ``margin`` of each other."""
        for link_a, link_b in self._pairs:
            if p.getClosestPoints(self.body, self.body, margin, linkIndexA=link_a,
                                  linkIndexB=link_b, physicsClientId=self.client):
                return True
        return False
