"""Free-hand grasp execution: the hand placed at a pose around a settled object, closed, lifted.

One :class:`GraspExecutor` owns one PyBullet client (``p.DIRECT``) holding the table, the
object and the hand; the world is saved once after the object has settled and restored before
every evaluation, so evaluations never influence each other and the same pose always gives
the same outcome.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType

import numpy as np

from graspbo.outcome import GraspOutcome, GraspPose, LiftResult, Sensing
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.closing import ClosingLaw
from graspbo.sim.console import redirect_fd
from graspbo.sim.contacts import ContactAccumulator, contact_jacobian, read_contact_points
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.hand_body import HandBody, hold_palm, load_hand, move_palm
from graspbo.sim.objects.catalogue import ObjectModel, load_object
from graspbo.sim.tactile import TactileSensor, TactileSpec
from graspbo.sim.world import (
    PhysicsSettings,
    SavedState,
    TableSpec,
    aabb,
    configure_physics,
    create_table,
    place_object,
    settle_object,
)

#: Where the hand waits while the object settles, metres above the table top.
PARK_HEIGHT = 2.0


class PhysicsFault(Exception):
    """A simulation run went wrong; ``reason`` is one of the outcome failure reasons."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class ClosingSettings:
    """When a closing counts as settled, and how contacts are read.

    Parameters
    ----------
    settle_velocity : float
        Joints count as still when every |joint velocity| is below this, rad/s, default 0.05
        (loaded joints creep at a few hundredths of a rad/s although the grasp is stable).
    settle_window : float
        How long the joints must stay still, seconds, default 0.05.
    max_time : float
        Cap on the closing phase, seconds of simulated time, default 1.5; a closing that
        reaches it ends normally unless the object is still moving fast.
    runaway_speed : float
        An object faster than this at the cap ends the run with ``"step_budget"``, m/s,
        default 0.1.
    averaging_steps : int
        Steps over which contact forces and taxel readings are averaged, default 10.
    penetration_tolerance : float
        A hand link counts as colliding with the object at the pose when they overlap by
        more than this, metres, default 0.5 mm.
    lost_distance : float
        An object farther than this from where it rested is lost, metres, default 0.5.
    """

    settle_velocity: float = 0.05
    settle_window: float = 0.05
    max_time: float = 1.5
    runaway_speed: float = 0.1
    averaging_steps: int = 10
    penetration_tolerance: float = 5e-4
    lost_distance: float = 0.5

    def __post_init__(self) -> None:
        for name in ("settle_velocity", "settle_window", "max_time", "runaway_speed",
                     "lost_distance"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"ClosingSettings.{name} must be positive")
        if self.averaging_steps < 1:
            raise ValueError("ClosingSettings.averaging_steps must be >= 1")
        if self.penetration_tolerance < 0.0:
            raise ValueError("ClosingSettings.penetration_tolerance must be >= 0")


@dataclass(frozen=True)
class LiftSettings:
    """The lift test.

    Parameters
    ----------
    height : float
        How far the palm is raised, metres, default 0.10.
    duration : float
        Time taken to raise it, seconds, default 1.0.
    hold_time : float
        Time the object must then stay in the hand, seconds, default 5.0.
    min_rise_fraction : float
        The object's centre of mass must end at least this fraction of ``height`` higher
        than before, default 0.5.
    """

    height: float = 0.10
    duration: float = 1.0
    hold_time: float = 5.0
    min_rise_fraction: float = 0.5

    def __post_init__(self) -> None:
        if not (self.height > 0.0 and self.duration > 0.0 and self.hold_time >= 0.0):
            raise ValueError("LiftSettings needs height > 0, duration > 0 and hold_time >= 0")
        if not 0.0 < self.min_rise_fraction <= 1.0:
            raise ValueError("LiftSettings.min_rise_fraction must be in (0, 1]")


def _pose_seed(seed: int, pose: GraspPose) -> np.random.SeedSequence:
    """Seed of the sensor noise of one evaluation: a function of the seed and the pose only,
    so a pose gives the same readings whenever and in whatever order it is evaluated."""
    data = np.concatenate([pose.position, pose.orientation,
                           [np.nan if pose.stiffness is None else pose.stiffness]])
    digest = hashlib.sha256(np.ascontiguousarray(data, dtype=np.float64).tobytes()).digest()
    words = np.frombuffer(digest[:16], dtype=np.uint32).tolist()
    return np.random.SeedSequence([seed, *words])


class GraspExecutor:
    """Executes free-hand grasps of one object in its own PyBullet client.

    Parameters
    ----------
    obj : ObjectModel or str or Path
        The object, or a catalogue name or file path for :func:`load_object`.
    hand : HandSpec
        The hand (default :class:`HandSpec` ()).
    sensing : {"ideal", "tactile"}
        Which contacts the outcomes' :attr:`GraspOutcome.contacts` returns; both lists are
        filled either way. Default ``"ideal"``.
    tactile : TactileSpec
        Taxel layout and sensor model.
    seed : int
        Seed of the tactile noise, default 0.
    physics, table, closing, lift : settings
        Engine, table, closing and lift-test settings (defaults documented on each class).
    ycb_dir : str or Path or None
        Where YCB objects are looked up when ``obj`` is a name.
    object_xy : tuple of float
        World (x, y) where the object's bounding box is centred before it settles.
    object_yaw : float
        Yaw of the object about world z, radians.

    Use it as a context manager (or call :meth:`close`): the client is always disconnected.
    """

    def __init__(
        self,
        obj: ObjectModel | str | Path,
        *,
        hand: HandSpec | None = None,
        sensing: Sensing = "ideal",
        tactile: TactileSpec | None = None,
        seed: int = 0,
        physics: PhysicsSettings | None = None,
        table: TableSpec | None = None,
        closing: ClosingSettings | None = None,
        lift: LiftSettings | None = None,
        ycb_dir: str | Path | None = None,
        object_xy: tuple[float, float] = (0.0, 0.0),
        object_yaw: float = 0.0,
    ) -> None:
        if sensing not in ("ideal", "tactile"):
            raise ValueError(f"sensing must be 'ideal' or 'tactile', got {sensing!r}")
        self.model = obj if isinstance(obj, ObjectModel) else load_object(obj, ycb_dir=ycb_dir)
        self.hand_spec = hand or HandSpec()
        self.sensing: Sensing = sensing
        self.tactile = TactileSensor(tactile or TactileSpec(), self.hand_spec)
        self.seed = int(seed)
        self.physics = physics or PhysicsSettings()
        self.table_spec = table or TableSpec()
        self.closing = closing or ClosingSettings()
        self.lift_settings = lift or LiftSettings()
        self.client = p.connect(p.DIRECT)
        self._state: SavedState | None = None
        try:
            self._build(object_xy, object_yaw)
        except Exception:
            self.close()
            raise

    def _build(self, object_xy: tuple[float, float], object_yaw: float) -> None:
        client = self.client
        configure_physics(client, self.physics)
        self.table = create_table(client, self.table_spec)
        self.object = place_object(client, self.model, self.table_spec, object_xy, object_yaw)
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
        self._bounds = (lower + margin, upper - margin)
        position, orientation = p.getBasePositionAndOrientation(self.object, physicsClientId=client)
        self._rest_position = np.array(position)
        self._rest_orientation = np.array(orientation)
        self._torque_scale = self._max_radius()
        self._park = (park, identity)
        self._state = SavedState(client)

    def _max_radius(self) -> float:
        """Largest distance from the centre of mass to the object's collision geometry."""
        vertices = None
        try:
            with redirect_fd(1):  # PyBullet prints "?" for primitive shapes
                count, data = p.getMeshData(self.object, -1, physicsClientId=self.client)
            if count > 0:
                vertices = np.array(data)
        except p.error:
            vertices = None
        position, orientation = self._rest_position, self._rest_orientation
        if vertices is None or vertices.ndim != 2:
            lower, upper = self._bounds
            corners = np.array([[x, y, z] for x in (lower[0], upper[0])
                                for y in (lower[1], upper[1]) for z in (lower[2], upper[2])])
            return float(np.linalg.norm(corners - position, axis=1).max())
        # getMeshData returns vertices in the link (inertial) frame.
        rotation = np.array(p.getMatrixFromQuaternion(orientation.tolist())).reshape(3, 3)
        world = vertices @ rotation.T + position
        return float(np.linalg.norm(world - position, axis=1).max())

    # ------------------------------------------------------------------ public interface
    @property
    def object_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World AABB ``(lower, upper)`` of the settled object, collision margin removed."""
        return self._bounds[0].copy(), self._bounds[1].copy()

    @property
    def object_center(self) -> np.ndarray:
        """Centre of mass of the settled object, world frame, shape (3,)."""
        return self._rest_position.copy()

    @property
    def torque_scale(self) -> float:
        """The object's maximum radius (torque scaling of the wrench metrics), metres."""
        return self._torque_scale

    def __enter__(self) -> GraspExecutor:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        """Free the saved state and disconnect the client (idempotent)."""
        if self.client is None or self.client < 0:
            return
        try:
            if self._state is not None and p.isConnected(self.client):
                self._state.remove()
        finally:
            if p.isConnected(self.client):
                p.disconnect(self.client)
            self.client = -1

    def execute(self, pose: GraspPose, *, lift: bool = False) -> GraspOutcome:
        """Place the open hand at ``pose``, close it, read the contacts (and lift if asked).

        Never raises for physics problems: they end the evaluation with ``outcome.failure``.
        """
        start = time.perf_counter()
        try:
            fields = self._execute(pose, lift)
        except PhysicsFault as fault:
            fields = {"feasible": True, "failure": fault.reason}
        except p.error:
            fields = {"feasible": True, "failure": "physics_nan"}
        fields.setdefault("object_center", self._rest_position)
        return GraspOutcome(
            sensing=self.sensing, torque_scale=self._torque_scale,
            wall_time=time.perf_counter() - start, **fields,
        )

    def lift(self, pose: GraspPose) -> LiftResult:
        """Execute the pose, then raise and hold; the lift test's result."""
        outcome = self.execute(pose, lift=True)
        if outcome.lift is not None:
            return outcome.lift
        if not outcome.feasible:
            reason = outcome.infeasible_reason
        elif outcome.failure is not None:
            reason = outcome.failure
        else:
            reason = "collision"
        return LiftResult(success=False, rise=0.0, slip=0.0, reason=reason)

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240,
               closed: bool = True) -> bytes:
        """PNG of two TinyRenderer views of the hand at ``pose`` (closed around the object)."""
        from graspbo.sim.render import render_views

        if closed:
            self.execute(pose)
        else:
            self._place(pose)
        target = (self._rest_position + pose.position) / 2.0
        return render_views(self.client, target, width=width, height=height)

    # ------------------------------------------------------------------ internals
    def _place(self, pose: GraspPose) -> None:
        assert self._state is not None
        self._state.restore()
        hand = self.hand
        hand.reset_palm(pose.position, pose.orientation)
        hand.reset_joints(self.hand_spec.preshape_angles)
        # restoreState keeps neither motor commands nor constraint targets: issue them again.
        move_palm(hand, self.constraint, pose.position, pose.orientation)
        hand.disable_velocity_motors()
        p.performCollisionDetection(physicsClientId=self.client)

    def _touches(self, other: int, tolerance: float, link: int | None = None) -> bool:
        kwargs = {} if link is None else {"linkIndexA": link}
        points = p.getClosestPoints(self.hand.body, other, distance=0.0,
                                    physicsClientId=self.client, **kwargs)
        return any(row[8] < -tolerance for row in points)

    def _colliding_links(self) -> tuple[str, ...]:
        tolerance = self.closing.penetration_tolerance
        return tuple(
            self.hand_spec.link_name(link) for link in [-1, *self.hand.joints]
            if self._touches(self.object, tolerance, link)
        )

    def _object_position(self) -> np.ndarray:
        position, _ = p.getBasePositionAndOrientation(self.object, physicsClientId=self.client)
        return np.array(position)

    def _check(self, object_position: np.ndarray) -> None:
        if not np.all(np.isfinite(object_position)):
            raise PhysicsFault("physics_nan")
        if not np.all(np.isfinite(self.hand.joint_angles())):
            raise PhysicsFault("physics_nan")
        if np.linalg.norm(object_position - self._rest_position) > self.closing.lost_distance:
            raise PhysicsFault("object_lost")
        if object_position[2] < self.table_spec.top_height - 0.02:
            raise PhysicsFault("object_lost")

    def _step(self, law: ClosingLaw, t: float) -> None:
        law.apply(self.hand, t)
        p.stepSimulation(physicsClientId=self.client)

    def _close(self, law: ClosingLaw) -> float:
        """Close until the joints settle or the cap; return the simulated closing time."""
        dt = self.physics.time_step
        quiet_needed = self.physics.steps(self.closing.settle_window)
        quiet = 0
        max_steps = self.physics.steps(max(self.closing.max_time, law.closing_duration))
        for step in range(max_steps):
            t = step * dt
            self._step(law, t)
            if step % 10 == 0:
                self._check(self._object_position())
            if t < law.closing_duration:
                continue
            still = np.abs(self.hand.joint_velocities()).max() < self.closing.settle_velocity
            quiet = quiet + 1 if still else 0
            if quiet >= quiet_needed:
                return (step + 1) * dt
        linear, _ = p.getBaseVelocity(self.object, physicsClientId=self.client)
        if np.linalg.norm(linear) > self.closing.runaway_speed:
            raise PhysicsFault("step_budget")
        return max_steps * dt

    def _execute(self, pose: GraspPose, lift: bool) -> dict[str, object]:
        self._place(pose)
        if self._touches(self.table, 0.0):
            return {"feasible": False, "infeasible_reason": "workbench_collision"}
        colliding = self._colliding_links()
        if colliding:
            return {"feasible": True, "colliding_links": colliding,
                    "joint_angles": self.hand.joint_angles()}
        return self._close_and_record(pose, lift)

    def _close_and_record(self, pose: GraspPose, lift: bool) -> dict[str, object]:
        """Close the hand placed at ``pose``, average the contacts over settled steps, and
        return the outcome's fields (with the lift test when ``lift``)."""
        law = ClosingLaw(self.hand_spec, pose.stiffness)
        closing_time = self._close(law)
        accumulator = ContactAccumulator()
        t = closing_time
        for _ in range(self.closing.averaging_steps):
            self._step(law, t)
            t += self.physics.time_step
            accumulator.add(read_contact_points(self.hand, self.object))
        object_position = self._object_position()
        self._check(object_position)
        fields = self._contacts(pose, accumulator)
        fields.update(
            feasible=True,
            joint_angles=self.hand.joint_angles(),
            object_center=object_position,
            object_displacement=float(np.linalg.norm(object_position - self._rest_position)),
        )
        if lift:
            fields["lift"] = self._lift(pose, law, t, accumulator)
        return fields

    def _contacts(self, pose: GraspPose, accumulator: ContactAccumulator) -> dict[str, object]:
        distal = self.hand_spec.distal_links
        true_contacts = accumulator.contacts(self.hand, distal)
        all_contacts = accumulator.contacts(self.hand)
        ideal = self.tactile.ideal_readings(self.hand, accumulator.samples)
        rng = np.random.default_rng(_pose_seed(self.seed, pose))
        taxels = self.tactile.sense(ideal, rng)
        tactile_contacts = self.tactile.contacts(self.hand, taxels)
        return {
            "true_contacts": tuple(true_contacts),
            "tactile_contacts": tuple(tactile_contacts),
            "all_contacts": tuple(all_contacts),
            "true_jacobian": contact_jacobian(self.hand, true_contacts),
            "tactile_jacobian": contact_jacobian(self.hand, tactile_contacts),
            "taxels": taxels,
            "true_contact_points": self.tactile.active_taxels(ideal),
            "tactile_contact_points": self.tactile.active_taxels(taxels),
        }

    def _in_contact(self, body: int) -> bool:
        points = p.getContactPoints(bodyA=self.object, bodyB=body, physicsClientId=self.client)
        return any(row[9] > 0.0 for row in points)

    def _palm_frame_position(self, world: np.ndarray) -> np.ndarray:
        position, orientation = self.hand.palm_pose()
        rotation = np.array(p.getMatrixFromQuaternion(orientation.tolist())).reshape(3, 3)
        return rotation.T @ (world - position)

    def _lift(self, pose: GraspPose, law: ClosingLaw, t: float,
              accumulator: ContactAccumulator) -> LiftResult:
        settings = self.lift_settings
        if not any(c.force > 0.0 for c in accumulator.contacts(self.hand)):
            return LiftResult(success=False, rise=0.0, slip=0.0, reason="not_grasped")
        start_world = self._object_position()
        start_palm = self._palm_frame_position(start_world)
        dt = self.physics.time_step
        raise_steps = self.physics.steps(settings.duration)
        total = raise_steps + self.physics.steps(settings.hold_time)
        orientation = pose.orientation
        for step in range(total):
            fraction = min(1.0, (step + 1) / raise_steps)
            target = pose.position + np.array([0.0, 0.0, settings.height * fraction])
            move_palm(self.hand, self.constraint, target, orientation)
            self._step(law, t)
            t += dt
            if step % 20 == 0:
                self._check(self._object_position())
        return self._judge_lift(start_world, start_palm)

    def _judge_lift(self, start_world: np.ndarray, start_palm: np.ndarray) -> LiftResult:
        """Score a finished lift and hold from the object's start position (world, palm)."""
        settings = self.lift_settings
        end_world = self._object_position()
        self._check(end_world)
        rise = float(end_world[2] - start_world[2])
        slip = float(np.linalg.norm(self._palm_frame_position(end_world) - start_palm))
        if self._in_contact(self.table):
            reason: str | None = "touched_table"
        elif (not self._in_contact(self.hand.body)
              or rise < settings.min_rise_fraction * settings.height):
            reason = "dropped"
        else:
            reason = None
        return LiftResult(success=reason is None, rise=rise, slip=slip, reason=reason)


def top_grasp_pose(executor: GraspExecutor, *, gap: float = 0.01, roll: float = 0.0,
                   offset: tuple[float, float] = (0.0, 0.0),
                   stiffness: float | None = None) -> GraspPose:
    """A palm-down pose centred over the object's bounding box, ``gap`` above its top.

    ``roll`` turns the hand about the vertical; ``offset`` shifts it in world (x, y).
    """
    lower, upper = executor.object_bounds
    center = (lower + upper) / 2.0
    position = [center[0] + offset[0], center[1] + offset[1], upper[2] + gap]
    # Palm +z (approach) along world -z: a half turn about x, then the roll about world z.
    quaternion = p.multiplyTransforms([0, 0, 0], p.getQuaternionFromEuler([0.0, 0.0, roll]),
                                      [0, 0, 0], [1.0, 0.0, 0.0, 0.0])[1]
    return GraspPose(position=position, orientation=quaternion, stiffness=stiffness)


__all__ = [
    "ClosingSettings",
    "GraspExecutor",
    "LiftSettings",
    "PhysicsFault",
    "top_grasp_pose",
]
