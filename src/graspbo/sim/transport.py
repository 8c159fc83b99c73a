"""The transport test: after the lift, carry the grasped object as an arm would, and judge
whether it stayed in the hand.

The palm follows a path of frames (world (4, 4)) on a schedule; the mount turns the path into
a drive (a free hand's constraint or weld target follows the frames, an arm follows IK
configurations through them) while the fingers keep closing under the compliant law, as during
the hold. The carry and its verdict are written once for both engines (:func:`carry`, over
:class:`~graspbo.sim.engine_scene.EngineScene`). The motion:

1. a horizontal move of :attr:`TransportSettings.move` (25 cm toward the arm's base by
   default; on the arm, the first direction of :data:`CARRY_HEADINGS` the IK can follow), on
   a minimum-jerk profile ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` whose duration is set by
   the stated peak acceleration: ``|s''| <= 10 / sqrt(3)`` per unit distance and time
   squared, so a move of ``D`` metres peaking at ``A`` m/s^2 takes ``sqrt(10 D / (sqrt(3)
   A))`` seconds (5 m/s^2 by default: half the object's weight in inertial load, forward as
   the arm starts and backward as it stops; 0.54 s, peak speed 0.87 m/s, within a 7-DoF
   arm's Cartesian speeds);
2. a stop (:attr:`TransportSettings.stop_time`, the object swinging out its momentum);
3. a wrist rotation of :attr:`TransportSettings.wrist_angle` (90 degrees) about the palm's
   approach axis, on the same profile over :attr:`TransportSettings.wrist_time` (1.5 s: peak
   angular speed 1.96 rad/s, below the 2.3 rad/s of an iiwa's last joint); for a grasp from
   the side it turns gravity by 90 degrees in the hand (on the arm, in the first sense of
   :data:`CARRY_SENSES` the IK can follow);
4. a hold (:attr:`TransportSettings.hold_time`).

The free hand follows the stated path. An arm may not reach it from where the grasp left the
palm, so the arm follows the first of :func:`carry_candidates` whose whole path its IK can
follow (planned before any physics, no candidate tried in simulation): the same move, profile,
stop, turn and hold, only the move's direction and the turn's sense differ; the carry is
unreachable only when none can be followed. The list is fixed, so a pose always gets the same
path.

The verdict compares the object's pose in the palm frame at the end with the one at the start
(after the lift): the centre of mass must not have moved more than :data:`SLIP_LIMIT` nor the
object turned more than :data:`TURN_LIMIT`, and it must still touch the hand and not the table.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspbo.outcome import GraspOutcome, GraspPose, LiftResult, TransportResult
from graspbo.sim.engine_scene import EngineScene
from graspbo.sim.physics_fault import PhysicsFault
from graspbo.transforms import axis_angle, matrix_to_quaternion, pose_transform, rotation_angle

#: A carried object whose centre of mass moved this far in the palm frame is no longer where
#: the grasp put it, metres: most of a fingertip pad's width (24 mm), so a placement after the
#: carry misses by it; several times the creep of a holding grasp over the lift's 5 s hold (a
#: few millimetres in this simulator with friction anchors on the pads).
SLIP_LIMIT = 0.02
#: A carried object turned by more than this in the palm frame has rotated out of the grasp's
#: contacts (a fingertip pad subtends about 30 degrees of a 5 cm-radius object; half of it),
#: radians.
TURN_LIMIT = math.radians(15.0)
#: Segments of each phase's path: 2.5 cm of the move or 9 degrees of the wrist rotation apart,
#: fine enough for the arm's joint interpolation between IK solutions to stay on the path.
PATH_SEGMENTS = 10
#: Peak acceleration of a minimum-jerk profile per unit distance and duration squared.
MINIMUM_JERK_PEAK = 10.0 / math.sqrt(3.0)
#: Directions of the arm's candidate carries, in the order tried: turns of the stated move
#: about the vertical, radians (counter-clockwise seen from above): the stated direction, a
#: quarter turn to either side of it, the opposite.
CARRY_HEADINGS = (0.0, math.pi / 2.0, -math.pi / 2.0, math.pi)
#: Senses of the arm's candidate wrist turns, in the order tried at each heading: the stated
#: one, then the opposite.
CARRY_SENSES = (1.0, -1.0)


@dataclass(frozen=True)
class TransportSettings:
    """The carry after the lift (module docstring).

    Parameters
    ----------
    move : tuple of float
        Horizontal displacement of the palm ``(dx, dy)``, world frame, metres; default
        ``(0.0, -0.25)``, toward the arm's base beside the table.
    peak_acceleration : float
        Largest acceleration of the move, m/s^2, default 5.0.
    stop_time : float
        Rest after the move, seconds, default 0.5.
    wrist_angle : float
        Rotation about the palm's approach axis (its +z), radians, default pi/2.
    wrist_time : float
        Duration of the rotation, seconds, default 1.5.
    hold_time : float
        Rest at the end, seconds, default 1.0.
    """

    move: tuple[float, float] = (0.0, -0.25)
    peak_acceleration: float = 5.0
    stop_time: float = 0.5
    wrist_angle: float = math.pi / 2.0
    wrist_time: float = 1.5
    hold_time: float = 1.0

    def __post_init__(self) -> None:
        if not (len(self.move) == 2 and all(math.isfinite(v) for v in self.move)
                and math.hypot(*self.move) > 0.0):
            raise ValueError(f"TransportSettings.move must be a non-zero (dx, dy), "
                             f"got {self.move!r}")
        if not (self.peak_acceleration > 0.0 and self.wrist_time > 0.0):
            raise ValueError("TransportSettings needs peak_acceleration > 0, wrist_time > 0")
        if not (self.stop_time >= 0.0 and self.hold_time >= 0.0
                and math.isfinite(self.wrist_angle)):
            raise ValueError("TransportSettings needs stop_time, hold_time >= 0 and a finite "
                             "wrist_angle")

    @property
    def move_time(self) -> float:
        """Duration of the move that peaks at :attr:`peak_acceleration`, seconds."""
        return math.sqrt(MINIMUM_JERK_PEAK * math.hypot(*self.move) / self.peak_acceleration)


def minimum_jerk(tau: float) -> float:
    """The minimum-jerk profile from rest to rest, ``s(tau)`` for ``tau`` in [0, 1]."""
    tau = min(1.0, max(0.0, tau))
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)


def transport_path(start: np.ndarray, settings: TransportSettings) -> np.ndarray:
    """The palm frames of the carry from the frame ``start`` (4, 4): the move's
    :data:`PATH_SEGMENTS` segments, then the wrist rotation's, shape (2 segments + 1, 4, 4)."""
    shift = np.array([*settings.move, 0.0])
    frames = []
    for k in range(PATH_SEGMENTS + 1):
        frame = start.copy()
        frame[:3, 3] += shift * k / PATH_SEGMENTS
        frames.append(frame)
    moved = frames[-1]
    turns = axis_angle(moved[:3, 2], settings.wrist_angle * np.arange(1, PATH_SEGMENTS + 1)
                       / PATH_SEGMENTS)
    for turn in turns:
        frame = moved.copy()
        frame[:3, :3] = turn @ moved[:3, :3]
        frames.append(frame)
    return np.array(frames)


def carry_candidates(frames: np.ndarray) -> list[np.ndarray]:
    """The candidate paths of a carry on the arm, in the order tried.

    Parameters
    ----------
    frames : ndarray, shape (n, 4, 4)
        The stated path (:func:`transport_path`), the first frame where the palm is now.

    Returns
    -------
    list of ndarray, each shape (n, 4, 4)
        For each heading of :data:`CARRY_HEADINGS` and, within it, each sense of
        :data:`CARRY_SENSES`: the path's positions turned by the heading about the vertical
        through the first frame, and each frame's rotation from the first inverted for the
        opposite sense (the wrist turns the other way about the same axis; the move's frames
        keep the first orientation). The first candidate is ``frames`` itself.
    """
    start = frames[0]
    relative = frames[:, :3, :3] @ start[:3, :3].T
    candidates = []
    for heading in CARRY_HEADINGS:
        turn = axis_angle(np.array([0.0, 0.0, 1.0]), [heading])[0]
        positions = start[:3, 3] + (frames[:, :3, 3] - start[:3, 3]) @ turn.T
        for sense in CARRY_SENSES:
            if heading == 0.0 and sense > 0.0:
                candidates.append(frames)
                continue
            rotations = relative if sense > 0.0 else np.transpose(relative, (0, 2, 1))
            path = frames.copy()
            path[:, :3, 3] = positions
            path[:, :3, :3] = rotations @ start[:3, :3]
            candidates.append(path)
    return candidates


def carry_choice(index: int) -> tuple[float, float]:
    """The heading (radians) and wrist sense of the carry ``index`` of
    :func:`carry_candidates` (0: the stated path, heading 0 and sense 1)."""
    heading, sense = divmod(index, len(CARRY_SENSES))
    return CARRY_HEADINGS[heading], CARRY_SENSES[sense]


def failed_transport(reason: str, lift: LiftResult | None = None) -> TransportResult:
    """The result of a transport that could not start (or of a lift that failed)."""
    return TransportResult(success=False, slip=0.0, turn=0.0, reason=reason, lift=lift)


def transport_of(outcome: GraspOutcome) -> TransportResult:
    """The transport test's result of an execution made with a transport: its transport, or,
    when none was made, a failed one naming why (the pose was infeasible, the execution
    failed, or the hand started in collision with the object and was not lifted)."""
    if outcome.transport is not None:
        return outcome.transport
    return failed_transport(outcome.infeasible_reason or outcome.failure or "collision",
                            outcome.lift)


def carry_schedule(settings: TransportSettings, dt: float) -> list[float]:
    """The path fraction at every step of the carry."""
    half = 0.5  # the move is the first half of the path's segments, the rotation the second
    fractions: list[float] = []
    for duration, start, span in ((settings.move_time, 0.0, half),
                                  (settings.stop_time, half, 0.0),
                                  (settings.wrist_time, half, half),
                                  (settings.hold_time, 1.0, 0.0)):
        steps = max(0, math.ceil(duration / dt - 1e-9))
        fractions += [start + span * minimum_jerk((i + 1) / steps) for i in range(steps)]
    return fractions


def frame_motion(frames: np.ndarray) -> Callable[[float], tuple[np.ndarray, np.ndarray]]:
    """The palm pose at a fraction (0 to 1) of the path ``frames`` (k, 4, 4), as a world
    position and an ``(x, y, z, w)`` quaternion: positions interpolated linearly, orientations
    by normalized quaternion interpolation (within 0.05 degrees of the constant-speed rotation
    for frames up to 10 degrees apart). How a free hand follows a path in either engine."""
    positions = frames[:, :3, 3]
    quaternions = np.array([matrix_to_quaternion(frame[:3, :3]) for frame in frames])
    segments = len(frames) - 1

    def at(fraction: float) -> tuple[np.ndarray, np.ndarray]:
        s = min(1.0, max(0.0, fraction)) * segments
        index = min(int(s), segments - 1)
        weight = s - index
        first, second = quaternions[index], quaternions[index + 1]
        second = second if float(first @ second) >= 0.0 else -second
        blend = (1.0 - weight) * first + weight * second
        position = positions[index] + weight * (positions[index + 1] - positions[index])
        return position, blend / np.linalg.norm(blend)

    return at


def transport_verdict(start: np.ndarray, end: np.ndarray, *, touches_table: bool,
                      touches_hand: bool, lift: LiftResult, path: int = 0) -> TransportResult:
    """The transport test's result from the object's frame in the palm's frame before and
    after the carry, (4, 4) each, and what the end shows: ``"dropped"`` when the object
    presses on the table or no longer on the hand, ``"slipped"`` past :data:`SLIP_LIMIT`,
    ``"turned"`` past :data:`TURN_LIMIT`; carried otherwise. ``path`` names the carry taken
    (:func:`carry_choice`)."""
    slip = float(np.linalg.norm(end[:3, 3] - start[:3, 3]))
    turn = float(rotation_angle(start[:3, :3], end[:3, :3]))
    if touches_table or not touches_hand:
        reason: str | None = "dropped"
    elif slip > SLIP_LIMIT:
        reason = "slipped"
    elif turn > TURN_LIMIT:
        reason = "turned"
    else:
        reason = None
    heading, sense = carry_choice(path)
    return TransportResult(success=reason is None, slip=slip, turn=turn, reason=reason,
                           lift=lift, heading=heading, wrist_sense=sense)


#: Plans a carry along a path of palm frames: the palm motion (a fraction of the way, before
#: every step) and which of :func:`carry_candidates` it follows, or why none can be followed.
CarryPlan = Callable[[np.ndarray], "tuple[Callable[[float], None], int] | str"]


def carry_lifted(scene: EngineScene, pose: GraspPose, lift: LiftResult, lift_height: float,
                 settings: TransportSettings, lost_distance: float,
                 plan: CarryPlan) -> TransportResult:
    """The transport test after the lift of ``pose``: a lift that did not hold is the
    transport's failure; else the carry of :func:`transport_path` from the lifted palm
    (``lift_height`` above ``pose``), moved as ``plan`` says, and judged (:func:`carry`).
    A path no candidate can follow, and a physics failure during the carry, are the
    transport's reason."""
    if not lift.success:
        return failed_transport(lift.reason or "dropped", lift)
    start = pose_transform(pose.position, pose.orientation)
    start[2, 3] += lift_height
    planned = plan(transport_path(start, settings))
    if isinstance(planned, str):
        return failed_transport(planned, lift)
    move, path = planned
    try:
        return carry(scene, move, settings, lost_distance, lift, path)
    except PhysicsFault as fault:
        return failed_transport(fault.reason, lift)


def carry(scene: EngineScene, move: Callable[[float], None], settings: TransportSettings,
          lost_distance: float, lift: LiftResult, path: int = 0) -> TransportResult:
    """Carry the lifted grasp with ``move`` on :func:`carry_schedule`, and judge
    (:func:`transport_verdict`); the same test in every engine.

    Parameters
    ----------
    scene : EngineScene
        The scene with the lifted object in the closed hand.
    move : callable
        Moves the palm to a fraction of the way along :func:`transport_path` and keeps the
        fingers closing as during the hold; called before every step.
    settings : TransportSettings
        The motion.
    lost_distance : float
        An object farther than this from its rest position is lost, metres.
    lift : LiftResult
        The lift before the carry (kept in the result).
    path : int
        Which of :func:`carry_candidates` ``move`` follows (0: the stated path); the result
        names its heading and wrist sense (:func:`carry_choice`).

    Raises
    ------
    PhysicsFault
        The state became non-finite or the object was lost.
    """
    start = scene.object_in_palm()
    for step, fraction in enumerate(carry_schedule(settings, scene.physics.time_step)):
        move(fraction)
        scene.step()
        if step % 20 == 0:
            scene.check_physics(scene.object_position(), lost_distance)
    scene.check_physics(scene.object_position(), lost_distance)
    return transport_verdict(start, scene.object_in_palm(),
                             touches_table=scene.object_touches_table(),
                             touches_hand=scene.object_touches_hand(), lift=lift, path=path)


__all__ = [
    "CARRY_HEADINGS",
    "CARRY_SENSES",
    "SLIP_LIMIT",
    "TURN_LIMIT",
    "CarryPlan",
    "TransportSettings",
    "carry",
    "carry_candidates",
    "carry_choice",
    "carry_lifted",
    "carry_schedule",
    "failed_transport",
    "frame_motion",
    "minimum_jerk",
    "transport_of",
    "transport_path",
    "transport_verdict",
]
