"""Grasp execution in simulation: a scene, a mount, and the one close/record/lift path.

A :class:`SimExecutor` owns one :class:`~graspbo.sim.scene.Scene` (its own PyBullet client
with the table, the settled object and the hand) and a :class:`~graspbo.sim.mounts.Mount` (a
free-floating hand or the hand on the arm). For every pose the scene is restored, the mount
places the open hand (counting the hand links that penetrate the object, n_j), the fingers
close under the compliant closing law, the contacts are
averaged over settled steps and read as the simulator and the taxels report them, and, when
asked, the grasp is lifted and held, then carried (:mod:`graspbo.sim.transport`). Evaluations
never influence each other and the same pose always gives the same outcome.
:class:`SimExecutor` implements :class:`graspbo.executor.Executor`.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from types import TracebackType
from typing import Literal

import numpy as np

from graspbo.executor import check_each, lift_of
from graspbo.grasp.normalization import MetricReferences
from graspbo.outcome import (
    GraspOutcome,
    GraspPose,
    LiftResult,
    RestPose,
    Sensing,
    TransportResult,
)
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.closing import ClosingLaw, ClosingSettings, close_hand
from graspbo.sim.contacts import ContactAccumulator, read_contact_points
from graspbo.sim.hand.model import HandModel, joint_coupling
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.lift import LiftDrive, LiftSettings, failed_lift, lift_and_hold
from graspbo.sim.mounts import ArmMount, FreeMount, Mount, Placement
from graspbo.sim.objects.catalogue import ObjectModel, load_object
from graspbo.sim.recording import OutcomeBuilder, pose_seed, record_contacts
from graspbo.sim.references import scene_references
from graspbo.sim.scene import PhysicsFault, Scene
from graspbo.sim.scene_executor import SceneQueries
from graspbo.sim.tactile import TactileSensor, TactileSpec
from graspbo.sim.transport import TransportSettings, carry_lifted, transport_of
from graspbo.sim.world import PhysicsSettings, TableSpec
from graspbo.transforms import quaternion_to_matrix

MountKind = Literal["free", "arm"]


class SimExecutor(SceneQueries):
    """Executes grasp poses in a simulated scene with a mount.

    Parameters
    ----------
    scene : Scene
        The world; closed by :meth:`close`. Its state is saved here, after the mount attached.
    mount : Mount
        Free hand or arm.
    sensing : {"ideal", "tactile"}
        Which contacts the outcome's metrics use: the simulator's ground truth at the
        fingertips, or the contacts rebuilt from the taxel readings.
    tactile : TactileSpec or None
        Taxel model (noise, threshold...); default :class:`TactileSpec` ().
    seed : int
        Seed of the tactile noise, default 0.
    closing, lift, transport : settings
        Closing, lift-test and transport-test settings (defaults documented on each class).

    Build one with :meth:`build`; use it as a context manager or call :meth:`close`.
    """

    scene: Scene

    def __init__(self, scene: Scene, mount: Mount, *, sensing: Sensing = "ideal",
                 tactile: TactileSpec | None = None, seed: int = 0,
                 closing: ClosingSettings | None = None,
                 lift: LiftSettings | None = None,
                 transport: TransportSettings | None = None) -> None:
        if sensing not in ("ideal", "tactile"):
            raise ValueError(f"sensing must be 'ideal' or 'tactile', got {sensing!r}")
        self.scene = scene
        self.mount = mount
        self.sensing: Sensing = sensing
        self.tactile = TactileSensor(tactile or TactileSpec(), scene.hand_spec)
        if sensing == "tactile" and not self.tactile.sensing:
            scene.close()
            raise ValueError("this robot's hand has no taxel pads (its description gives no "
                             "pad_frame): use --sensing ideal")
        self.seed = int(seed)
        self.closing = closing or ClosingSettings()
        self.lift_settings = lift or LiftSettings()
        self.transport_settings = transport or TransportSettings()
        self._references: dict[tuple[float, int], MetricReferences] = {}
        try:
            mount.attach(scene)
            scene.save()
        except Exception:
            scene.close()
            raise

    @classmethod
    def build(cls, obj: ObjectModel | str | Path, mount: Mount | MountKind = "free", *,
              hand: HandModel | None = None, physics: PhysicsSettings | None = None,
              table: TableSpec | None = None, ycb_dir: str | Path | None = None,
              object_xy: tuple[float, float] = (0.0, 0.0), object_yaw: float = 0.0,
              object_rest: RestPose | None = None, scale: float = 1.0,
              sensing: Sensing = "ideal", tactile: TactileSpec | None = None, seed: int = 0,
              closing: ClosingSettings | None = None,
              lift: LiftSettings | None = None) -> SimExecutor:
        """Build the scene of ``obj`` (a model, catalogue name or file) with ``mount``.

        ``mount`` is a mount or ``"free"`` / ``"arm"`` for the default :class:`FreeMount` /
        :class:`ArmMount` (the one place where a configuration's mode picks the mount).
        ``object_xy`` is where the object's bounding box is centred before it settles,
        ``object_yaw`` its yaw about world z (``object_rest``, a rest pose to start from
        instead: :class:`graspbo.world.ObjectSpec`); ``scale`` scales the object uniformly;
        ``ycb_dir`` is where YCB objects are looked up.
        """
        if sensing not in ("ideal", "tactile"):
            raise ValueError(f"sensing must be 'ideal' or 'tactile', got {sensing!r}")
        if mount == "free":
            mount = FreeMount()
        elif mount == "arm":
            mount = ArmMount()
        elif isinstance(mount, str):
            raise ValueError(f"mode must be 'free' or 'arm', got {mount!r}")
        model = obj if isinstance(obj, ObjectModel) else load_object(obj, ycb_dir=ycb_dir)
        if scale != 1.0:
            model = model.scaled(scale)
        scene = Scene(model, hand or HandSpec(), physics or PhysicsSettings(),
                      table or TableSpec(), object_xy=object_xy, object_yaw=object_yaw,
                      object_rest=object_rest)
        return cls(scene, mount, sensing=sensing, tactile=tactile, seed=seed, closing=closing,
                   lift=lift)

    # ------------------------------------------------------------------ the Executor contract
    def reseeded(self, seed: int) -> SimExecutor:
        """This executor with the tactile noise of ``seed``, sharing its scene and mount.

        The outcomes are those of an executor built with ``seed`` (the noise of an evaluation
        is a function of the seed and the pose only); closing either closes both.
        """
        view = copy.copy(self)
        view.seed = int(seed)
        return view

    def _compute_references(self, mu: float, edges: int) -> MetricReferences:
        """The object's best surface-triple metrics and the hand's uniformity maximum (cached
        on disk per object, pose and hand; :mod:`graspbo.sim.references`)."""
        return scene_references(self.scene, mu=mu, edges=edges)

    def check(self, pose: GraspPose) -> str | None:
        """Why ``pose`` is infeasible (Q_c = 0) without closing the hand, or ``None``."""
        return self.mount.check(self.scene, pose, self.closing.penetration_tolerance)

    def check_many(self, poses: Sequence[GraspPose]) -> list[str | None]:
        """:meth:`check` of every pose, in order."""
        return check_each(self, poses)

    def starts_in_object(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Whether the open hand at each pose starts inside the object (``n_j > 0`` before
        closing; kinematic, nothing stepped), shape (n,) bool."""
        tolerance = self.closing.penetration_tolerance
        return np.array([bool(self.mount.start_collisions(self.scene, pose, tolerance))
                         for pose in poses], dtype=bool)

    def execute(self, pose: GraspPose, *, lift: bool = False,
                transport: bool = False) -> GraspOutcome:
        """Place the open hand at ``pose``, close it, read the contacts (and lift if asked;
        lift and carry for ``transport``).

        Never raises for physics problems: they end the evaluation with ``outcome.failure``
        (a physics failure during the carry is the transport's reason instead).
        """
        build = OutcomeBuilder(self.sensing, self.scene.torque_scale, self.scene.object_center)
        try:
            return self._execute(pose, lift or transport, transport, build)
        except PhysicsFault as fault:
            return build.failed(fault.reason)
        except p.error:
            return build.failed("physics_nan")

    def lift(self, pose: GraspPose) -> LiftResult:
        """Execute the pose, then raise and hold; the lift test's result."""
        # no lift without a closed hand: the hand started in collision with the object
        return lift_of(self.execute(pose, lift=True), unreported="collision")

    def transport(self, pose: GraspPose) -> TransportResult:
        """Execute the pose, lift, hold and carry it; the transport test's result."""
        return transport_of(self.execute(pose, transport=True))

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240,
               closed: bool = True) -> bytes:
        """PNG of two TinyRenderer views of the hand at ``pose`` (closed around the object,
        the contacts the metrics score ringed), each showing the whole object and hand."""
        if closed:
            contacts = self.execute(pose).contacts
        else:
            self.mount.place(self.scene, pose, self.closing.penetration_tolerance)
            contacts = ()
        approach = quaternion_to_matrix(pose.orientation)[:, 2]
        return self.scene.render(np.array([c.position for c in contacts]).reshape(-1, 3),
                                 approach, width=width, height=height)

    def close(self) -> None:
        """Disconnect the scene's client (idempotent)."""
        self.scene.close()

    def __enter__(self) -> SimExecutor:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # ------------------------------------------------------------------ internals
    def _execute(self, pose: GraspPose, lift: bool, transport: bool,
                 build: OutcomeBuilder) -> GraspOutcome:
        scene, settings = self.scene, self.closing
        placement = self.mount.place(scene, pose, settings.penetration_tolerance)
        if placement.infeasible_reason is not None:
            return build.infeasible(placement.infeasible_reason)
        # A hand that starts inside the object is closed and scored too (Eq. 8 weighs its
        # metric by Q_f and adds AR for its n_j colliding links).
        law = ClosingLaw(scene.hand_spec, pose.stiffness)
        t = close_hand(scene, law, settings)
        accumulator = ContactAccumulator()
        for _ in range(settings.averaging_steps):
            law.apply(scene.hand, t)
            scene.step()
            t += scene.physics.time_step
            accumulator.add(read_contact_points(scene.hand, scene.object))
        object_position = scene.object_position()
        scene.check_physics(object_position, settings.lost_distance)
        rng = np.random.default_rng(pose_seed(self.seed, pose))
        record = record_contacts(scene.hand, self.tactile, accumulator, rng)
        joint_angles = scene.hand.joint_angles()
        result = self._lift(pose, placement, law, t, accumulator) if lift else None
        carried = self._transport(pose, law, t, result) if transport and result else None
        outcome = build.grasped(
            record, colliding_links=placement.colliding_links, joint_angles=joint_angles,
            object_center=object_position,
            object_displacement=float(np.linalg.norm(object_position - scene.object_center)),
            lift=result, joint_coupling=joint_coupling(scene.hand_spec),
        )
        return replace(outcome, transport=carried) if carried else outcome

    def _lift(self, pose: GraspPose, placement: Placement, law: ClosingLaw, t: float,
              accumulator: ContactAccumulator) -> LiftResult:
        if not any(c.force > 0.0 for c in accumulator.contacts(self.scene.hand)):
            return failed_lift("not_grasped")
        drive = self.mount.lift_drive(self.scene, pose, placement, self.lift_settings.height)
        if isinstance(drive, str):
            return failed_lift(drive)
        return lift_and_hold(self.scene, drive, law, t, self.lift_settings,
                             self.closing.lost_distance)

    def _transport(self, pose: GraspPose, law: ClosingLaw, t: float,
                   lift: LiftResult) -> TransportResult:
        """Carry a lift that held, the closing law continued from ``t`` (the lift's start)."""
        scene, settings = self.scene, self.lift_settings
        dt = scene.physics.time_step
        t += dt * (scene.physics.steps(settings.duration)
                   + scene.physics.steps(settings.hold_time))

        def plan(frames: np.ndarray) -> tuple[LiftDrive, int] | str:
            planned = self.mount.path_drive(scene, frames)
            if isinstance(planned, str):
                return planned
            drive, path = planned

            def move(fraction: float) -> None:
                nonlocal t
                drive(fraction)
                law.apply(scene.hand, t)
                t += dt

            return move, path

        return carry_lifted(scene, pose, lift, settings.height, self.transport_settings,
                            self.closing.lost_distance, plan)


def top_grasp_pose(executor: SimExecutor, *, gap: float = 0.01, roll: float = 0.0,
                   offset: tuple[float, float] = (0.0, 0.0),
                   stiffness: float | None = None) -> GraspPose:
    """A palm-down pose centred over the object's bounding box, ``gap`` above its top.

    ``roll`` turns the hand about the vertical; ``offset`` shifts it in world (x, y).
    """
    lower, upper = executor.object_bounds
    center = (lower + upper) / 2.0
    position = np.array([center[0] + offset[0], center[1] + offset[1], upper[2] + gap])
    # Palm +z (approach) along world -z: a half turn about x, then the roll about world z.
    quaternion = p.multiplyTransforms([0, 0, 0], p.getQuaternionFromEuler([0.0, 0.0, roll]),
                                      [0, 0, 0], [1.0, 0.0, 0.0, 0.0])[1]
    return GraspPose(position=position, orientation=quaternion, stiffness=stiffness)


__all__ = ["MountKind", "SimExecutor", "top_grasp_pose"]
