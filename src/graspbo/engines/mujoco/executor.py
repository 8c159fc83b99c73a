"""Grasp execution in MuJoCo for the hand, free or on the arm: the executor contract
(:class:`graspbo.executor.Executor`) over a :class:`~graspbo.engines.mujoco.scene.MujocoScene`.

For every pose the scene is restored, the mount puts the open hand at the pose or says why it
cannot (:mod:`graspbo.engines.mujoco.mounts`, with the reasons of :mod:`graspbo.sim.mounts`;
the hand links penetrating the object are counted), the fingers close under the compliant
closing law, the contacts are averaged over settled steps and read as MuJoCo and the taxels
report them, and, when asked, the grasp is lifted and held, then carried (the transport
test of :mod:`graspbo.sim.transport`, written once for both engines). Settings, the outcome's shape
and the random draws of the taxel noise are those of
:class:`graspbo.sim.executor.SimExecutor`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from types import TracebackType

import numpy as np

from graspbo.engines.mujoco.closing import close_hand, command
from graspbo.engines.mujoco.contacts import contact_jacobian, read_contact_points
from graspbo.engines.mujoco.lift import lift_and_hold
from graspbo.engines.mujoco.mjcf import MujocoPhysics
from graspbo.engines.mujoco.mounts import MujocoArmMount, MujocoFreeMount, MujocoMount
from graspbo.engines.mujoco.references import mujoco_references
from graspbo.engines.mujoco.render import render_scene
from graspbo.engines.mujoco.scene import MujocoScene
from graspbo.engines.mujoco.tactile import ideal_readings, taxel_contacts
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
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.closing import ClosingLaw, ClosingSettings
from graspbo.sim.contact_average import ContactAverage
from graspbo.sim.executor import MountKind
from graspbo.sim.hand.model import HandModel, joint_coupling
from graspbo.sim.hand.spec import HandSpec
from graspbo.sim.lift import LiftSettings, failed_lift
from graspbo.sim.mounts import Placement
from graspbo.sim.objects.catalogue import ObjectModel, load_object
from graspbo.sim.objects.parts import object_parts
from graspbo.sim.physics_fault import PhysicsFault
from graspbo.sim.recording import ContactRecord, OutcomeBuilder, pose_seed
from graspbo.sim.scene_executor import SceneQueries
from graspbo.sim.tactile import TactileSensor, TactileSpec
from graspbo.sim.transport import TransportSettings, carry_lifted, transport_of
from graspbo.sim.world import TableSpec


class MujocoExecutor(SceneQueries):
    """Executes grasp poses of the hand, free or on the arm, in a MuJoCo scene.

    Parameters
    ----------
    scene : MujocoScene
        The world (its state saved).
    mount : MujocoMount or None
        What carries the hand; default the free hand (:class:`MujocoFreeMount`).
    sensing : {"ideal", "tactile"}
        Which contacts the outcome's metrics use.
    tactile : TactileSpec or None
        Taxel model; default :class:`TactileSpec` ().
    seed : int
        Seed of the tactile noise.
    closing, lift, transport : settings
        As :class:`graspbo.sim.executor.SimExecutor` takes them.

    Build one with :meth:`build`.
    """

    scene: MujocoScene

    def __init__(self, scene: MujocoScene, mount: MujocoMount | None = None, *,
                 sensing: Sensing = "ideal",
                 tactile: TactileSpec | None = None, seed: int = 0,
                 closing: ClosingSettings | None = None,
                 lift: LiftSettings | None = None,
                 transport: TransportSettings | None = None) -> None:
        if sensing not in ("ideal", "tactile"):
            raise ValueError(f"sensing must be 'ideal' or 'tactile', got {sensing!r}")
        self.scene = scene
        self.mount = mount or MujocoFreeMount(scene)
        self.sensing: Sensing = sensing
        self.tactile = TactileSensor(tactile or TactileSpec(), scene.hand_spec)
        self.seed = int(seed)
        self.closing = closing or ClosingSettings()
        self.lift_settings = lift or LiftSettings()
        self.transport_settings = transport or TransportSettings()
        self._references: dict[tuple[float, int], MetricReferences] = {}

    @classmethod
    def build(cls, obj: ObjectModel | str | Path, mount: MountKind = "free", *,
              hand: HandModel | None = None, arm: ArmSpec | None = None,
              physics: MujocoPhysics | None = None, table: TableSpec | None = None,
              ycb_dir: str | Path | None = None, object_xy: tuple[float, float] = (0.0, 0.0),
              object_yaw: float = 0.0, object_rest: RestPose | None = None,
              scale: float = 1.0, sensing: Sensing = "ideal",
              tactile: TactileSpec | None = None, seed: int = 0,
              closing: ClosingSettings | None = None,
              lift: LiftSettings | None = None,
              transport: TransportSettings | None = None) -> MujocoExecutor:
        """Build the scene of ``obj`` (a model, catalogue name or file) with the hand (the
        generated CLASH by default, or a described hand) free or on an arm (``mount``; the
        arguments of :meth:`graspbo.sim.executor.SimExecutor.build`).

        The arm is ``arm`` (a described robot's:
        :func:`graspbo.sim.robot_parts.robot_arm`), by default the KUKA iiwa of
        :class:`~graspbo.sim.arm.robot.ArmSpec`, which carries only the generated hand.

        Raises
        ------
        graspbo.sim.objects.ObjectNotFoundError, graspbo.sim.objects.ObjectPlacementError
            The object cannot be found, read or placed.
        ValueError
            ``mount`` is not a mode, or a described hand is asked on an arm without its
            ``arm`` spec.
        """
        model = obj if isinstance(obj, ObjectModel) else load_object(obj, ycb_dir=ycb_dir)
        if scale != 1.0:
            model = model.scaled(scale)
        spec = tactile or TactileSpec()
        if mount not in ("free", "arm"):
            raise ValueError(f"mode must be 'free' or 'arm', got {mount!r}")
        if mount == "arm" and arm is None and hand is not None and not isinstance(hand, HandSpec):
            raise ValueError(f"robot {hand.name!r} on its arm in MuJoCo: not yet; use "
                             "--engine pybullet")
        scene = MujocoScene(object_parts(model), hand or HandSpec(), spec,
                            physics or MujocoPhysics(), table or TableSpec(),
                            object_xy=object_xy, object_yaw=object_yaw,
                            object_rest=object_rest,
                            arm=(arm or ArmSpec()) if mount == "arm" else None)
        carrier = MujocoArmMount(scene) if mount == "arm" else MujocoFreeMount(scene)
        return cls(scene, carrier, sensing=sensing, tactile=spec, seed=seed, closing=closing,
                   lift=lift, transport=transport)

    # ------------------------------------------------------------------ the Executor contract
    def _compute_references(self, mu: float, edges: int) -> MetricReferences:
        """The object's best surface-triple metrics and the hand's uniformity maximum
        (:func:`graspbo.engines.mujoco.references.mujoco_references`)."""
        return mujoco_references(self.scene, mu=mu, edges=edges)

    def check(self, pose: GraspPose) -> str | None:
        """Why ``pose`` is infeasible (Q_c = 0) without closing the hand, or ``None``."""
        return self.mount.check(pose, self.closing.penetration_tolerance)

    def check_many(self, poses: Sequence[GraspPose]) -> list[str | None]:
        """:meth:`check` of every pose, in order."""
        return check_each(self, poses)

    def starts_in_object(self, poses: Sequence[GraspPose]) -> np.ndarray:
        """Whether the open hand at each pose starts inside the object (``n_j > 0`` before
        closing; kinematic, nothing stepped), shape (n,) bool."""
        tolerance = self.closing.penetration_tolerance
        return np.array([bool(self.mount.start_collisions(pose, tolerance))
                         for pose in poses], dtype=bool)

    def execute(self, pose: GraspPose, *, lift: bool = False,
                transport: bool = False) -> GraspOutcome:
        """Place the open hand at ``pose``, close it, read the contacts (and lift if asked;
        lift and carry for ``transport``).

        Never raises for physics problems: they end the evaluation with ``outcome.failure``
        (a physics failure during the carry is the transport's reason instead).
        """
        scene = self.scene
        build = OutcomeBuilder(self.sensing, scene.torque_scale, scene.object_center)
        placement = self.mount.place(pose, self.closing.penetration_tolerance)
        if placement.infeasible_reason is not None:
            return build.infeasible(placement.infeasible_reason)
        try:
            law = ClosingLaw(scene.hand_spec, pose.stiffness)
            t = close_hand(scene, law, self.closing)
            average = ContactAverage()
            for _ in range(self.closing.averaging_steps):
                command(scene, law, t)
                scene.step()
                t += scene.physics.time_step
                average.add(read_contact_points(scene))
            position = scene.object_position()
            scene.check_physics(position, self.closing.lost_distance)
            record = self._record(average, np.random.default_rng(pose_seed(self.seed, pose)))
            joint_angles = scene.joint_angles()
            result = self._lift(pose, placement, average) if lift or transport else None
        except PhysicsFault as fault:
            return build.failed(fault.reason)
        carried = self._transport(pose, result) if transport and result else None
        outcome = build.grasped(
            record, colliding_links=placement.colliding_links, joint_angles=joint_angles,
            object_center=position,
            object_displacement=float(np.linalg.norm(position - scene.object_center)),
            lift=result, joint_coupling=joint_coupling(scene.hand_spec))
        return replace(outcome, transport=carried) if carried else outcome

    def lift(self, pose: GraspPose) -> LiftResult:
        """Execute the pose, then raise and hold; the lift test's result."""
        # no lift without a closed hand: the hand started in collision with the object
        return lift_of(self.execute(pose, lift=True), unreported="collision")

    def transport(self, pose: GraspPose) -> TransportResult:
        """Execute the pose, lift, hold and carry it; the transport test's result."""
        return transport_of(self.execute(pose, transport=True))

    def render(self, pose: GraspPose, *, width: int = 320, height: int = 240) -> bytes:
        """PNG of the hand closed at ``pose`` (:func:`graspbo.engines.mujoco.render.render_scene`).

        Raises
        ------
        graspbo.engines.mujoco.render.RenderUnavailable
            No OpenGL backend (EGL or OSMesa) can be started on this machine.
        """
        self.execute(pose)
        return render_scene(self.scene, width=width, height=height)

    def close(self) -> None:
        """Release the mount's kinematic client (the model and data are freed with the
        executor, and every picture closes its own renderer; idempotent)."""
        self.mount.close()

    def __enter__(self) -> MujocoExecutor:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    # ------------------------------------------------------------------ internals
    def _record(self, average: ContactAverage, rng: np.random.Generator) -> ContactRecord:
        scene, sensor = self.scene, self.tactile
        true_contacts = average.link_contacts(scene.hand_spec, scene.hand_spec.distal_links)
        if not sensor.sensing:  # a hand without taxels senses nothing (recording.py's rule)
            return ContactRecord(
                true_contacts=tuple(true_contacts), tactile_contacts=(),
                all_contacts=tuple(average.link_contacts(scene.hand_spec)),
                true_jacobian=contact_jacobian(scene, true_contacts), tactile_jacobian=None,
                taxels=None, true_contact_points=None, tactile_contact_points=None)
        ideal = ideal_readings(scene, sensor, average.samples)
        taxels = sensor.sense(ideal, rng)
        tactile_contacts = taxel_contacts(scene, sensor, taxels)
        return ContactRecord(
            true_contacts=tuple(true_contacts),
            tactile_contacts=tuple(tactile_contacts),
            all_contacts=tuple(average.link_contacts(scene.hand_spec)),
            true_jacobian=contact_jacobian(scene, true_contacts),
            tactile_jacobian=contact_jacobian(scene, tactile_contacts),
            taxels=taxels,
            true_contact_points=sensor.active_taxels(ideal),
            tactile_contact_points=sensor.active_taxels(taxels),
        )

    def _lift(self, pose: GraspPose, placement: Placement,
              average: ContactAverage) -> LiftResult:
        if not average.link_contacts(self.scene.hand_spec):
            return failed_lift("not_grasped")
        move = self.mount.lift_move(pose, placement, self.lift_settings.height)
        if isinstance(move, str):
            return failed_lift(move)
        return lift_and_hold(self.scene, move, self.lift_settings, self.closing.lost_distance)

    def _transport(self, pose: GraspPose, lift: LiftResult) -> TransportResult:
        """Carry a lift that held from where the lift left the palm; the closure command
        stays where the lift kept it."""
        return carry_lifted(self.scene, pose, lift, self.lift_settings.height,
                            self.transport_settings, self.closing.lost_distance,
                            self.mount.path_drive)


__all__ = ["MujocoExecutor"]
