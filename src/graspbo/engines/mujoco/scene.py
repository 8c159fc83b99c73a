"""The MuJoCo scene: one model and data with the table, the settled object and the hand (free,
or on the arm).

As :class:`graspbo.sim.scene.Scene` does in PyBullet: the object is placed (its box centred at
the given (x, y), its bottom on the table top, its base frame turned by the yaw: PyBullet's
base frame is the URDF's inertial frame, which a URDF may turn against the link) and settles
while the hand waits far above, and the state is saved; every evaluation starts from it again
(``mj_setState`` of the full integration state, so the same pose always replays the same
steps). Everything that acts on the scene goes through its methods.
"""

from __future__ import annotations

import mujoco
import numpy as np

from graspbo.engines.mujoco.arm_model import arm_scene_model, flange_id, put_palm_on_flange
from graspbo.engines.mujoco.mjcf import (
    OBJECT,
    OBJECT_GROUP,
    OVERLAP_EASE_TIME,
    OVERLAP_TIME_CONSTANT,
    PALM,
    PALM_TARGET,
    MujocoPhysics,
    hand_contact_time_constant,
    scene_mjcf,
)
from graspbo.outcome import RestPose
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.engine_scene import SettledObject
from graspbo.sim.hand.model import HandModel
from graspbo.sim.objects import ObjectPlacementError
from graspbo.sim.objects.parts import ObjectParts, rest_placement
from graspbo.sim.scene import PARK_HEIGHT
from graspbo.sim.tactile import TactileSpec
from graspbo.sim.world import TableSpec
from graspbo.transforms import matrix_to_quaternion, quaternion_to_matrix, yaw_matrix

#: The state :meth:`MujocoScene.save` keeps: everything a step depends on.
STATE = mujoco.mjtState.mjSTATE_INTEGRATION
#: The object counts as resting when its speed (and a tenth of its angular speed) stays below
#: this for :data:`SETTLE_WINDOW` seconds, m/s (the PyBullet scene's criterion).
SETTLE_SPEED, SETTLE_WINDOW = 1e-3, 0.1
#: How far (m) the settled object's lowest point may be from the table top (a resting contact
#: penetrates by a fraction of a millimetre; a centimetre means it fell off or sank through).
RESTING_TOLERANCE = 0.01


def mujoco_quaternion(xyzw: np.ndarray) -> np.ndarray:
    """MuJoCo's (w, x, y, z) of a project quaternion (x, y, z, w)."""
    x, y, z, w = np.asarray(xyzw, dtype=float)
    return np.array([w, x, y, z])


def placement(parts: ObjectParts, xy: tuple[float, float], yaw: float,
              table_top: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the object's link frame goes before it settles, as PyBullet places it
    (:func:`graspbo.sim.world.place_object`): its position and rotation matrix.

    PyBullet loads the link at ``yaw``, centres the box its collision shape reports at ``xy``
    and then sets its base frame, the URDF's inertial frame, to ``yaw``: the object turns
    about its centre of mass by the inverse of the inertial frame's rotation against the link
    (:attr:`ObjectParts.inertial_rotation`, identity in most URDFs). The centre of that box is
    the centre of the link-frame box of the parts turned with the link (Bullet keeps a box's
    centre when it bounds a turned box). The bottom is put on the table top.
    """
    turn = yaw_matrix(yaw)
    rotation = turn @ parts.inertial_rotation.T
    points = parts.surface_points()
    box_center = (points.min(axis=0) + points.max(axis=0)) / 2.0
    # the box centred, then the turn about the centre of mass (nothing with no turn)
    position = -(turn @ box_center) + (turn @ parts.center - rotation @ parts.center)
    low = (points @ rotation.T)[:, 2].min()
    return np.array([xy[0] + position[0], xy[1] + position[1], table_top - low]), rotation


class MujocoScene(SettledObject):
    """The table, the object resting on it and the free hand, in one MuJoCo model.

    Parameters
    ----------
    parts : ObjectParts
        The object's convex parts, mass and friction.
    hand : HandModel
        The hand: the generated CLASH, or a described hand
        (:mod:`graspbo.engines.mujoco.described`).
    tactile : TactileSpec
        The taxel layout of the pads (their sites in the model).
    physics : MujocoPhysics
        Step, gravity, friction cone settings.
    table : TableSpec
        The table.
    object_xy, object_yaw : placement
        Where the object's box is centred before it settles, and its yaw, radians.
    object_rest : RestPose or None
        A rest pose to start the object from instead
        (:func:`~graspbo.sim.objects.parts.rest_placement`; another engine's settled object),
        before it settles here.
    arm : ArmSpec or None
        The arm carrying the hand (:func:`graspbo.engines.mujoco.arm_model.add_arm`), or
        ``None`` for the free hand; the arm waits straight up while the object settles.

    Raises
    ------
    ObjectPlacementError
        The object did not come to rest on the table.
    """

    def __init__(self, parts: ObjectParts, hand: HandModel, tactile: TactileSpec,
                 physics: MujocoPhysics, table: TableSpec, *,
                 object_xy: tuple[float, float] = (0.0, 0.0), object_yaw: float = 0.0,
                 object_rest: RestPose | None = None, arm: ArmSpec | None = None) -> None:
        self.parts = parts
        self.arm_spec = arm
        self._friction = parts.friction
        self.hand_spec = hand
        self.physics = physics
        self.table_spec = table
        if object_rest is None:
            position, rotation = placement(parts, object_xy, object_yaw, table.top_height)
        else:
            position, rotation = rest_placement(parts, object_rest, table.top_height)
            object_xy = (object_rest[0], object_rest[1])
        park = np.array([object_xy[0], object_xy[1], table.top_height + PARK_HEIGHT])
        text = scene_mjcf(hand, tactile, parts, table, physics, position, rotation, park)
        self.model = (mujoco.MjModel.from_xml_string(text) if arm is None
                      else arm_scene_model(text, arm, table, hand.palm_size[2]))
        self.data = mujoco.MjData(self.model)
        self._ids()
        if arm is not None:
            put_palm_on_flange(self.model, self.data, flange_id(self.model, arm),
                               arm.palm_mount(hand.palm_size[2]))
        self._settle()
        self._state = np.zeros(mujoco.mj_stateSize(self.model, STATE))
        mujoco.mj_getState(self.model, self.data, self._state, STATE)
        self._rest_position = self.object_position()
        self._rest_orientation = matrix_to_quaternion(
            self.data.xmat[self.object_body].reshape(3, 3) @ parts.inertial_rotation)
        world = self.object_surface_points()
        lower, upper = world.min(axis=0), world.max(axis=0)
        self._bounds = (lower, upper)
        self._torque_scale = float(np.linalg.norm(world - self._rest_position, axis=1).max())
        if abs(lower[2] - table.top_height) > RESTING_TOLERANCE:
            raise ObjectPlacementError(
                f"the object {parts.label!r} did not come to rest on the table (its lowest "
                f"point ended {lower[2] - table.top_height:+.3f} m from the table top)")

    def _ids(self) -> None:
        model, spec = self.model, self.hand_spec
        self.object_body = model.body(OBJECT).id
        self.palm_body = model.body(PALM).id
        self.table_geom = model.geom("table").id
        self.object_geoms = frozenset(int(g) for g in np.flatnonzero(
            model.geom_bodyid == self.object_body))
        self._object_geom_ids = np.array(sorted(self.object_geoms))
        #: The time constant the hand's contacts with the object stiffen to as it closes
        #: (:meth:`ease_hand_contacts`); ``None``: the paper's hand, MuJoCo's default throughout.
        self._closed_contact_time = hand_contact_time_constant(spec)
        self.joint_ids = np.array([model.joint(n).id for n in spec.joint_names])
        #: Body of each hand link (the child of hand joint ``j``).
        self.link_bodies = [int(model.jnt_bodyid[j]) for j in self.joint_ids]
        #: Hand geom id -> the hand spec's link index (-1: the palm), every geom of a body.
        links = {body: index - 1 for index, body in enumerate((self.palm_body,
                                                                *self.link_bodies))}
        self.hand_links = {g: links[int(model.geom_bodyid[g])] for g in range(model.ngeom)
                           if int(model.geom_bodyid[g]) in links}
        #: The hand's geoms that collide (its visual geoms left out), for the closing sweep.
        self._hand_collision_geoms = np.array(sorted(
            g for g in self.hand_links
            if model.geom_contype[g] != 0 or model.geom_conaffinity[g] != 0), dtype=int)
        self.joint_qpos = np.array([model.joint(n).qposadr[0] for n in spec.joint_names])
        self.joint_dofs = np.array([model.joint(n).dofadr[0] for n in spec.joint_names])
        self.hand_actuators = np.array([model.actuator(n).id for n in spec.joint_names])
        self.palm_qpos = model.joint(PALM).qposadr[0]
        self.palm_dof = model.joint(PALM).dofadr[0]
        self.object_dof = model.joint(OBJECT).dofadr[0]
        self.mocap = model.body(PALM_TARGET).mocapid[0]

    def _settle(self) -> None:
        quiet, needed = 0, self.physics.steps(SETTLE_WINDOW)
        self.reset_joints(self.hand_spec.preshape_angles)
        for _ in range(self.physics.steps(self.physics.object_settle_time)):
            self.step()
            speed = self.data.qvel[self.object_dof:self.object_dof + 6]
            moving = max(np.linalg.norm(speed[:3]), 0.1 * np.linalg.norm(speed[3:])) > SETTLE_SPEED
            quiet = 0 if moving else quiet + 1
            if quiet >= needed:
                return

    # ------------------------------------------------------------------ the settled object
    @property
    def friction(self) -> float:
        """The object's current lateral friction coefficient (its own, before the product
        with the hand's or the table's)."""
        return self._friction

    @property
    def nominal_friction(self) -> float:
        """The object's lateral friction coefficient as built."""
        return self.parts.friction

    def set_friction(self, coefficient: float) -> None:
        """Set the object's lateral friction coefficient (kept until set again): its contacts
        with the hand and the table take its product with theirs, as in PyBullet."""
        coefficient = self._friction = float(coefficient)
        self.model.geom_friction[self._object_geom_ids, 0] = (coefficient
                                                              * self.hand_spec.lateral_friction)
        self.model.pair_friction[:, :2] = coefficient * self.table_spec.lateral_friction

    def object_position(self) -> np.ndarray:
        """The object's current centre of mass, world frame, shape (3,)."""
        return self.data.xipos[self.object_body].copy()

    def object_surface_points(self) -> np.ndarray:
        """The object's surface points (:meth:`ObjectParts.surface_points`) where it is now."""
        rotation = self.data.xmat[self.object_body].reshape(3, 3)
        return self.parts.surface_points() @ rotation.T + self.data.xpos[self.object_body]

    # ------------------------------------------------------------------ state and the hand
    def restore(self) -> None:
        """Return to the saved state (object settled, hand parked open, command zero)."""
        mujoco.mj_setState(self.model, self.data, self._state, STATE)
        mujoco.mj_forward(self.model, self.data)

    def reset_joints(self, angles: np.ndarray) -> None:
        """Teleport the finger joints to ``angles`` at rest."""
        self.data.qpos[self.joint_qpos] = angles
        self.data.qvel[self.joint_dofs] = 0.0

    def ease_hand_contacts(self, t: float) -> None:
        """Set a described hand's contacts with the object for time ``t`` after the closing
        started: their time constant goes from MuJoCo's default
        (:data:`~graspbo.engines.mujoco.mjcf.OVERLAP_TIME_CONSTANT`) to the stiff one over
        :data:`~graspbo.engines.mujoco.mjcf.OVERLAP_EASE_TIME`, so a pose that starts in the
        object is pushed out of it as gently as PyBullet does, and the closed grip is stiff
        (the object's geoms set the parameters of their contacts with the hand). The paper's
        hand keeps MuJoCo's default throughout."""
        if self._closed_contact_time is None:
            return
        share = min(max(t / OVERLAP_EASE_TIME, 0.0), 1.0)
        self.model.geom_solref[self._object_geom_ids, 0] = (
            OVERLAP_TIME_CONSTANT + share * (self._closed_contact_time - OVERLAP_TIME_CONSTANT))

    def joint_angles(self) -> np.ndarray:
        """Finger joint angles, radians, shape (n_joints,)."""
        return self.data.qpos[self.joint_qpos].copy()

    def joint_velocities(self) -> np.ndarray:
        """Finger joint velocities, rad/s, shape (n_joints,)."""
        return self.data.qvel[self.joint_dofs].copy()

    def place_palm(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Restore, then teleport the open hand's palm frame (and the weld's target) to a
        world pose (quaternion x, y, z, w), at rest, and update the contacts."""
        self.restore()
        quat = mujoco_quaternion(orientation)
        self.data.qpos[self.palm_qpos:self.palm_qpos + 3] = position
        self.data.qpos[self.palm_qpos + 3:self.palm_qpos + 7] = quat
        self.data.qvel[self.palm_dof:self.palm_dof + 6] = 0.0
        self.move_palm(position, orientation)
        self.reset_joints(self.hand_spec.preshape_angles)
        mujoco.mj_forward(self.model, self.data)

    def move_palm(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Move the mocap body the palm is welded to."""
        self.data.mocap_pos[self.mocap] = position
        self.data.mocap_quat[self.mocap] = mujoco_quaternion(orientation)

    def palm_frame_position(self, world: np.ndarray) -> np.ndarray:
        """A world point in the palm's frame, shape (3,)."""
        rotation = self.data.xmat[self.palm_body].reshape(3, 3)
        return rotation.T @ (world - self.data.xpos[self.palm_body])

    def object_in_palm(self) -> np.ndarray:
        """The object's centre-of-mass frame in the palm's frame, (4, 4)."""
        data = self.data

        def frame(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
            matrix = np.eye(4)
            matrix[:3, :3] = rotation.reshape(3, 3)
            matrix[:3, 3] = position
            return matrix

        palm = frame(data.xmat[self.palm_body], data.xpos[self.palm_body])
        held = frame(data.ximat[self.object_body], data.xipos[self.object_body])
        return np.linalg.inv(palm) @ held

    def finger_joint_axes(self) -> dict[int, np.ndarray]:
        """World unit direction of every finger joint's axis in the hand's current state, by
        joint index of the hand spec (the PyBullet scene's keys)."""
        mujoco.mj_kinematics(self.model, self.data)
        axes = self.data.xaxis[self.joint_ids]
        return {j: axes[j] / np.linalg.norm(axes[j]) for j in range(len(self.joint_ids))}

    def step(self) -> None:
        """Advance the simulation by one time step."""
        mujoco.mj_step(self.model, self.data)

    # ------------------------------------------------------------------ queries
    def _hand_contacts(self, other: frozenset[int]) -> list[tuple[int, float, int]]:
        """(hand link, signed distance, contact index) of the current hand-``other`` contacts."""
        found = []
        for index in range(self.data.ncon):
            contact = self.data.contact[index]
            pair = (int(contact.geom1), int(contact.geom2))
            for hand_geom, other_geom in (pair, pair[::-1]):
                if hand_geom in self.hand_links and other_geom in other:
                    found.append((self.hand_links[hand_geom], float(contact.dist), index))
        return found

    def hand_touches_table(self) -> bool:
        """True when the hand penetrates the table."""
        return any(dist < 0.0 for _, dist, _ in self._hand_contacts(
            frozenset({self.table_geom})))

    def colliding_links(self, tolerance: float) -> tuple[str, ...]:
        """Names of the hand links penetrating the object by more than ``tolerance``, palm
        first then in joint order."""
        links = {link for link, dist, _ in self._hand_contacts(self.object_geoms)
                 if dist < -tolerance}
        return tuple(self.hand_spec.link_name(link) for link in sorted(links))

    def object_touches_table(self) -> bool:
        """True when the object presses on the table."""
        return self._object_pressed({self.table_geom})

    def object_touches_hand(self) -> bool:
        """True when the object presses on the hand."""
        return self._object_pressed(set(self.hand_links))

    def _object_pressed(self, geoms: set[int]) -> bool:
        force = np.zeros(6)
        for index in range(self.data.ncon):
            contact = self.data.contact[index]
            pair = {int(contact.geom1), int(contact.geom2)}
            if pair & self.object_geoms and pair & geoms:
                mujoco.mj_contactForce(self.model, self.data, index, force)
                if force[0] > 0.0:
                    return True
        return False

    def _state_finite(self) -> bool:
        """True when the joint positions of the whole model are finite."""
        return bool(np.all(np.isfinite(self.data.qpos)))

    def object_speed(self) -> float:
        """The object's linear speed, m/s."""
        return float(np.linalg.norm(self.data.qvel[self.object_dof:self.object_dof + 3]))

    def ray(self, start: np.ndarray, direction: np.ndarray) -> tuple[float, np.ndarray]:
        """Distance along ``direction`` (a vector; the distance is in its lengths) from
        ``start`` to the object's surface, and the surface's outward normal there; ``inf``
        and zeros when the ray misses the object."""
        groups = np.zeros(6, dtype=np.uint8)
        groups[OBJECT_GROUP] = 1
        geom = np.array([-1], dtype=np.int32)
        normal = np.zeros(3)
        distance = mujoco.mj_ray(self.model, self.data, np.asarray(start, dtype=float),
                                 np.asarray(direction, dtype=float), groups, 1, -1, geom, normal)
        if distance < 0.0 or int(geom[0]) not in self.object_geoms:
            return np.inf, np.zeros(3)
        return float(distance), normal

    def approach_distances(self, positions: np.ndarray, orientations: np.ndarray,
                           reach: float) -> np.ndarray:
        """Distance from each position along its palm +z axis to the object's surface, metres
        (``inf`` beyond ``reach`` or off the object); the scene is restored first."""
        self.restore()
        if len(positions) == 0:
            return np.zeros(0)
        axes = quaternion_to_matrix(orientations)[..., :, 2].reshape(-1, 3)
        distances = np.array([self.ray(start, axis)[0] for start, axis in zip(
            positions, axes, strict=True)])
        return np.where(distances <= reach, distances, np.inf)

    def closing_reaches(self, position: np.ndarray, orientation: np.ndarray, path: np.ndarray,
                        margin: float) -> bool:
        """True when the hand, its palm at the pose (quaternion x, y, z, w), comes within
        ``margin`` metres of the settled object at some posture of ``path`` (finger joint
        angles, shape (k, n_joints); :func:`graspbo.sim.closing_sweep.closing_path`).

        Kinematic: the postures are set and their geoms placed (``mj_kinematics``), nothing
        is stepped; the distances are MuJoCo's (``mj_geomDistance``) for the pairs whose
        bounding spheres come within ``margin``. The scene is restored after.
        """
        model, data = self.model, self.data
        hand, parts = self._hand_collision_geoms, self._object_geom_ids
        radii = model.geom_rbound[hand][:, None] + model.geom_rbound[parts][None, :] + margin
        self.place_palm(position, orientation)
        try:
            for angles in path:
                data.qpos[self.joint_qpos] = angles
                mujoco.mj_kinematics(model, data)
                gaps = np.linalg.norm(data.geom_xpos[hand][:, None, :]
                                      - data.geom_xpos[parts][None, :, :], axis=2)
                for i, j in zip(*np.nonzero(gaps <= radii), strict=True):
                    # the distance is capped at its distmax: only a smaller one is within
                    if mujoco.mj_geomDistance(model, data, int(hand[i]), int(parts[j]),
                                              2.0 * margin, None) < margin:
                        return True
            return False
        finally:
            self.restore()


__all__ = ["STATE", "MujocoScene", "mujoco_quaternion", "placement"]
