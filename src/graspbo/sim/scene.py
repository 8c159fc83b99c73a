"""The simulated scene: one PyBullet client with the table, the settled object and the hand.

A :class:`Scene` is built once; the object settles on the table while the hand waits far above
it, and the state is saved. Before every evaluation the state is restored, so evaluations never
influence each other. Everything that acts on the scene (the mounts that place the hand, the
closing, the lift test, the perturbed world) goes through its public methods.
"""

from __future__ import annotations

import numpy as np

from graspbo.outcome import RestPose
from graspbo.sim.bullet import (
    CONTACT_DISTANCE,
    CONTACT_LINK_A,
    CONTACT_NORMAL_FORCE,
    LINK_FRAME_ORIENTATION,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.console import redirect_fd
from graspbo.sim.engine_scene import SettledObject
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand_body import HandBody, hold_palm, load_hand, move_palm
from graspbo.sim.objects.catalogue import ObjectModel
from graspbo.sim.objects.parts import object_parts
from graspbo.sim.physics_fault import PhysicsFault
from graspbo.sim.settled import check_resting, check_solid, max_radius, resting_bottom
from graspbo.sim.world import (
    PhysicsSettings,
    SavedState,
    TableSpec,
    aabb,
    configure_physics,
    create_table,
    place_object,
    rest_object,
    settle_object,
)
from graspbo.transforms import apply_transform, pose_transform, quaternion_to_matrix

#: Where the hand waits while the object settles, metres above the table top.
PARK_HEIGHT = 2.0
#: Rays per side of the grid that finds the object's surface extremes.
BOUNDS_RAYS = 48
#: Index of the joint axis (in the link frame) in a ``getJointInfo`` row.
JOINT_AXIS = 13


class Scene(SettledObject):
    """The table, the object resting on it and the hand, in their own PyBullet client.

    Parameters
    ----------
    model : ObjectModel
        The object.
    hand : HandModel
        The hand.
    physics, table : settings
        Engine and table settings.
    object_xy : tuple of float
        World (x, y) where the object's bounding box is centred before it settles.
    object_yaw : float
        Yaw of the object about world z, radians.
    object_rest : RestPose or None
        A rest pose to start the object from instead (:func:`graspbo.sim.world.rest_object`;
        another engine's settled object), before it settles here.

    The state is not saved by the constructor: add what else belongs to the world (an arm),
    then call :meth:`save`. Call :meth:`close` to disconnect the client.
    """

    def __init__(self, model: ObjectModel, hand: HandModel, physics: PhysicsSettings,
                 table: TableSpec, *, object_xy: tuple[float, float] = (0.0, 0.0),
                 object_yaw: float = 0.0, object_rest: RestPose | None = None) -> None:
        self.model = model
        self.hand_spec = hand
        self.physics = physics
        self.table_spec = table
        self.client = p.connect(p.DIRECT)
        self._state: SavedState | None = None
        try:
            self._build(object_xy, object_yaw, object_rest)
        except Exception:
            self.close()
            raise

    def _build(self, object_xy: tuple[float, float], object_yaw: float,
               object_rest: RestPose | None) -> None:
        client = self.client
        configure_physics(client, self.physics)
        self.table = create_table(client, self.table_spec)
        if object_rest is None:
            self.object = place_object(client, self.model, self.table_spec, object_xy,
                                       object_yaw)
        else:
            self.object = rest_object(client, self.model, self.table_spec, object_rest)
            object_xy = (object_rest[0], object_rest[1])
        park = np.array([object_xy[0], object_xy[1], self.table_spec.top_height + PARK_HEIGHT])
        identity = np.array([0.0, 0.0, 0.0, 1.0])
        self.hand: HandBody = load_hand(client, self.hand_spec, park, identity)
        self.constraint = hold_palm(self.hand, park, identity)
        move_palm(self.hand, self.constraint, park, identity)
        settle_object(client, self.object, self.physics)
        lower, upper = aabb(client, self.object)
        # Bullet pads every AABB by the collision margin; the resting object's box reaches
        # below the table top by about that margin.
        margin = float(np.clip(self.table_spec.top_height - lower[2], 0.0, 0.01))
        position, orientation = p.getBasePositionAndOrientation(self.object, physicsClientId=client)
        self._rest_position = np.array(position)
        self._rest_orientation = np.array(orientation)
        vertices = self._collision_vertices()
        check_solid(self.model.label, vertices)
        low, high = self._tighten(lower + margin, upper - margin)
        top = self.table_spec.top_height
        low[2] = resting_bottom(low[2], self._part_points() if vertices is None else vertices,
                                top)
        self._bounds = (low, high)
        check_resting(self.model.label, low, high, top, self.hand_spec.finger_length,
                      self.model.scale)
        self._torque_scale = max_radius(self._rest_position, vertices, self._bounds)
        self._nominal_friction = self.friction

    def _tighten(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The AABB cut to where the object's surface really is.

        The AABB of a compound of convex hulls can be much larger than its hulls (the upright
        drill's: 0.20 x 0.19 m around 0.165 x 0.124 m of geometry). A grid of rays shot at the
        box from each side (and down from above) finds the surface's extremes; the box keeps
        one grid step of slack, so a box that is already tight is not changed.
        """
        grid = np.linspace(0.0, 1.0, BOUNDS_RAYS)
        span = upper - lower
        step = span / (BOUNDS_RAYS - 1)
        found_low, found_high = upper.copy(), lower.copy()
        for axis in range(3):
            others = [a for a in range(3) if a != axis]
            u, v = np.meshgrid(grid, grid, indexing="ij")
            plane = np.zeros((u.size, 3))
            plane[:, others[0]] = lower[others[0]] + u.ravel() * span[others[0]]
            plane[:, others[1]] = lower[others[1]] + v.ravel() * span[others[1]]
            sides = (1.0,) if axis == 2 else (-1.0, 1.0)  # the bottom rests on the table
            for side in sides:
                start, end = plane.copy(), plane.copy()
                start[:, axis] = (upper if side > 0 else lower)[axis] + 0.05 * side
                end[:, axis] = (lower if side > 0 else upper)[axis]
                hits = [row[3] for row in p.rayTestBatch(
                    start.tolist(), end.tolist(), physicsClientId=self.client)
                    if row[0] == self.object]
                if hits:
                    points = np.array(hits)
                    found_low = np.minimum(found_low, points.min(axis=0))
                    found_high = np.maximum(found_high, points.max(axis=0))
        if np.any(found_low > found_high):
            return lower, upper
        tight_low = np.maximum(lower, found_low - step)
        tight_high = np.minimum(upper, found_high + step)
        tight_low[2] = lower[2]  # the support plane
        return tight_low, tight_high

    def _collision_vertices(self) -> np.ndarray | None:
        """World positions ``(n, 3)`` of the settled object's collision mesh vertices, or
        ``None`` when PyBullet has none for it (a primitive shape)."""
        try:
            with redirect_fd(1):  # PyBullet prints "?" for primitive shapes
                count, data = p.getMeshData(self.object, -1, physicsClientId=self.client)
        except p.error:
            return None
        vertices = np.array(data)
        if count == 0 or vertices.ndim != 2:
            return None
        # getMeshData returns vertices in the link (inertial) frame.
        return apply_transform(pose_transform(self._rest_position, self._rest_orientation),
                               vertices)

    def _part_points(self) -> np.ndarray:
        """World positions ``(n, 3)`` of the settled object's primitive parts' surface points
        (:meth:`~graspbo.sim.objects.parts.ObjectParts.surface_points`: box corners,
        cylinder rims), for an object PyBullet has no mesh vertices of: the box Bullet gives a
        turned compound of primitives reaches centimetres beyond them."""
        parts = object_parts(self.model)
        base = quaternion_to_matrix(self._rest_orientation)
        link = base @ parts.inertial_rotation.T
        return (parts.surface_points() - parts.center) @ link.T + self._rest_position

    # ------------------------------------------------------------------ the settled object
    @property
    def friction(self) -> float:
        """The object's current lateral friction coefficient."""
        return float(p.getDynamicsInfo(self.object, -1, physicsClientId=self.client)[1])

    @property
    def nominal_friction(self) -> float:
        """The object's lateral friction coefficient as built."""
        return self._nominal_friction

    def set_friction(self, coefficient: float) -> None:
        """Set the object's lateral friction coefficient (kept until set again)."""
        p.changeDynamics(self.object, -1, lateralFriction=float(coefficient),
                         physicsClientId=self.client)

    def object_position(self) -> np.ndarray:
        """The object's current centre of mass, world frame, shape (3,)."""
        position, _ = p.getBasePositionAndOrientation(self.object, physicsClientId=self.client)
        return np.array(position)

    # ------------------------------------------------------------------ state
    def save(self) -> None:
        """Save the current state as the one :meth:`restore` returns to (replaces a saved one)."""
        if self._state is not None:
            self._state.remove()
        self._state = SavedState(self.client)

    def restore(self) -> None:
        """Return to the saved state, the hand at its open preshape."""
        if self._state is None:
            raise RuntimeError("the scene's state has not been saved")
        self._state.restore()
        self.hand.reset_joints(self.hand_spec.preshape_angles)

    def close(self) -> None:
        """Free the saved state and disconnect the client (idempotent)."""
        if self.client < 0:
            return
        try:
            if self._state is not None and p.isConnected(self.client):
                self._state.remove()
        finally:
            if p.isConnected(self.client):
                p.disconnect(self.client)
            self.client = -1

    # ------------------------------------------------------------------ the hand
    def move_palm(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Drive the palm's holding constraint toward a pose (force-limited by the hand spec)."""
        move_palm(self.hand, self.constraint, position, orientation)

    def hold_palm(self, position: np.ndarray, orientation: np.ndarray) -> None:
        """Hold the palm at a pose, the fingers under torque control alone.

        ``restoreState`` keeps neither motor commands nor constraint targets: call this after
        every placement.
        """
        self.move_palm(position, orientation)
        self.hand.disable_velocity_motors()

    def palm_frame_position(self, world: np.ndarray) -> np.ndarray:
        """A world point in the palm's frame, shape (3,)."""
        position, orientation = self.hand.palm_pose()
        return quaternion_to_matrix(orientation).T @ (world - position)

    def object_in_palm(self) -> np.ndarray:
        """The object's centre-of-mass frame in the palm's frame, (4, 4)."""
        position, orientation = p.getBasePositionAndOrientation(self.object,
                                                                physicsClientId=self.client)
        palm = pose_transform(*self.hand.palm_pose())
        return np.linalg.inv(palm) @ pose_transform(position, orientation)

    def finger_joint_axes(self) -> dict[int, np.ndarray]:
        """World unit direction of every finger joint's axis in the hand's current state."""
        hand, client = self.hand, self.client
        axes = {}
        for joint in hand.joints:
            local = np.array(p.getJointInfo(hand.body, joint, physicsClientId=client)[JOINT_AXIS])
            state = p.getLinkState(hand.body, joint, computeForwardKinematics=1,
                                   physicsClientId=client)
            rotation = quaternion_to_matrix(state[LINK_FRAME_ORIENTATION])
            axis = rotation @ local
            axes[joint] = axis / np.linalg.norm(axis)
        return axes

    # ------------------------------------------------------------------ queries
    def hand_penetrates(self, body: int, tolerance: float, link: int | None = None) -> bool:
        """True when the hand (or one of its links) overlaps ``body`` by more than ``tolerance``."""
        kwargs = {} if link is None else {"linkIndexA": link}
        points = p.getClosestPoints(self.hand.body, body, distance=0.0,
                                    physicsClientId=self.client, **kwargs)
        return any(row[CONTACT_DISTANCE] < -tolerance for row in points)

    def hand_touches_table(self) -> bool:
        """True when the hand touches or penetrates the table."""
        return self.hand_penetrates(self.table, 0.0)

    def colliding_links(self, tolerance: float) -> tuple[str, ...]:
        """Names of the hand links penetrating the object by more than ``tolerance``."""
        return tuple(
            self.hand_spec.link_name(link) for link in [-1, *self.hand.joints]
            if self.hand_penetrates(self.object, tolerance, link)
        )

    def links_penetrating_object(self, body: int, tolerance: float) -> list[int]:
        """Link indices of ``body`` (-1 its base) penetrating the object by more than
        ``tolerance``, metres, in ascending order."""
        points = p.getClosestPoints(body, self.object, 0.0, physicsClientId=self.client)
        return sorted({row[CONTACT_LINK_A] for row in points
                       if row[CONTACT_DISTANCE] < -tolerance})

    def ignore_collision(self, body: int, link: int, hand_link: int) -> None:
        """Let ``link`` of ``body`` and the hand's ``hand_link`` (-1 the palm) pass through
        each other from now on (a part the hand is bolted to)."""
        p.setCollisionFilterPair(body, self.hand.body, link, hand_link, 0,
                                 physicsClientId=self.client)

    def object_speed(self) -> float:
        """The object's linear speed now, m/s."""
        linear, _ = p.getBaseVelocity(self.object, physicsClientId=self.client)
        return float(np.linalg.norm(linear))

    def object_touches(self, body: int) -> bool:
        """True when the object presses on ``body`` (a contact with positive normal force)."""
        points = p.getContactPoints(bodyA=self.object, bodyB=body, physicsClientId=self.client)
        return any(row[CONTACT_NORMAL_FORCE] > 0.0 for row in points)

    def object_touches_table(self) -> bool:
        """True when the object presses on the table."""
        return self.object_touches(self.table)

    def object_touches_hand(self) -> bool:
        """True when the object presses on the hand."""
        return self.object_touches(self.hand.body)

    def _state_finite(self) -> bool:
        """True when the hand's joint angles are finite."""
        return bool(np.all(np.isfinite(self.hand.joint_angles())))

    def approach_distances(self, positions: np.ndarray, orientations: np.ndarray,
                           reach: float) -> np.ndarray:
        """Distance from each position along its palm +z axis to the object's surface.

        Parameters
        ----------
        positions : ndarray, shape (n, 3)
        orientations : ndarray, shape (n, 4)
            Palm quaternions (x, y, z, w).
        reach : float
            Length of the rays, metres.

        Returns
        -------
        ndarray, shape (n,)
            Metres; ``inf`` where the ray misses the object. The scene is restored first.
        """
        self.restore()
        if len(positions) == 0:
            return np.zeros(0)
        axes = quaternion_to_matrix(orientations)[..., :, 2].reshape(-1, 3)
        ends = positions + reach * axes
        rows = p.rayTestBatch(positions.tolist(), ends.tolist(), physicsClientId=self.client)
        return np.array([reach * row[2] if row[0] == self.object else np.inf for row in rows])

    def closing_reaches(self, position: np.ndarray, orientation: np.ndarray, path: np.ndarray,
                        margin: float) -> bool:
        """True when the hand, its palm at the pose (quaternion x, y, z, w), comes within
        ``margin`` metres of the settled object at some posture of ``path`` (finger joint
        angles, shape (k, n_joints); :func:`graspbo.sim.closing_sweep.closing_path`).

        Kinematic: the hand is teleported through the postures, nothing is stepped, and the
        scene is restored before and after.
        """
        self.restore()
        try:
            self.hand.reset_palm(position, orientation)
            for angles in path:
                self.hand.reset_joints(angles)
                if p.getClosestPoints(self.hand.body, self.object, margin,
                                      physicsClientId=self.client):
                    return True
            return False
        finally:
            self.restore()

    def step(self) -> None:
        """Advance the simulation by one time step."""
        p.stepSimulation(physicsClientId=self.client)

    def detect_collisions(self) -> None:
        """Update the contact and overlap queries for the current poses without stepping."""
        p.performCollisionDetection(physicsClientId=self.client)

    def render(self, contacts: np.ndarray, approach: np.ndarray, *, width: int,
               height: int) -> bytes:
        """PNG of the two views of the scene as it is that best show the hand, whole object
        and hand in each, ``contacts`` (k, 3) ringed (:func:`graspbo.sim.render.render_grasp`);
        ``approach`` is the palm's approach axis."""
        from graspbo.sim.render import render_grasp

        hand, client = self.hand, self.client
        # The object's tight box where the object now is (Bullet's AABB of a compound can be
        # far larger than the object), and the hand's links.
        shift = self.object_position() - self._rest_position
        boxes = [(self._bounds[0] + shift, self._bounds[1] + shift)]
        boxes += [p.getAABB(hand.body, link, physicsClientId=client)
                  for link in [-1, *hand.joints]]
        subject = (np.min([box[0] for box in boxes], axis=0),
                   np.max([box[1] for box in boxes], axis=0))
        links = np.array([state[0] for state in p.getLinkStates(hand.body, hand.joints,
                                                                physicsClientId=client)])
        marks = np.asarray(contacts, dtype=float).reshape(-1, 3)
        return render_grasp(client, subject, approach=approach,
                            hand_points=np.vstack([links, marks]), contacts=marks,
                            table_height=self.table_spec.top_height, width=width,
                            height=height)


__all__ = ["PARK_HEIGHT", "PhysicsFault", "Scene"]
