"""The simulator playing a real robot: it executes a pose and reports only what a robot measures.

:class:`SimulatedRobot` runs a pose in graspbo's PyBullet world with tactile fingertips and
returns a :class:`graspbo.robot.RobotReport`: the taxel readings of each fingertip patch, each
patch's frame and geometric Jacobian from the simulated hand's forward kinematics, the finger
joint angles and the feasibility flags. The simulator's own contact list is not passed on: the
service rebuilds the contacts from the readings, as it does for a real hand.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from graspbo.outcome import GraspPose
from graspbo.robot import FingertipReading, RobotReport, TaxelLayout
from graspbo.sim import SimExecutor

#: Columns of the patch frame (x along the taxel columns, y along the rows toward the tip,
#: z into the finger) in the simulated distal link's frame, whose pad faces local -x.
_PATCH_IN_LINK = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _matrix_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation matrix (Shepperd's method, w >= 0)."""
    m = rotation
    trace = np.trace(m)
    if trace > 0.0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    quaternion = np.array(q)
    return quaternion if quaternion[3] >= 0.0 else -quaternion


class SimulatedRobot:
    """A free-floating hand over the table in PyBullet, reporting like a real robot.

    Parameters
    ----------
    executor : SimExecutor
        The simulated world, built with ``sensing="tactile"`` (not closed here).
    """

    def __init__(self, executor: SimExecutor) -> None:
        self.executor = executor
        spec = executor.tactile.spec
        self.layout = TaxelLayout(rows=spec.rows, cols=spec.cols, pitch=spec.pitch,
                                  threshold=spec.threshold)
        centers = executor.tactile.centers
        # The patch origin is the centre of the taxel grid, on the pad.
        self._origin_in_link = centers.reshape(-1, 3).mean(axis=0)

    def _frame(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        """World position and rotation of a link's frame (its joint's frame)."""
        hand = self.executor.scene.hand
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=hand.client)
        return np.array(state[4]), np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)

    def _patch(self, link: int, taxels: np.ndarray) -> FingertipReading:
        """The patch on ``link``: its frame from forward kinematics and its geometric Jacobian."""
        hand = self.executor.scene.hand
        frame_position, rotation = self._frame(link)
        origin = frame_position + rotation @ self._origin_in_link
        # Geometric Jacobian of the patch frame: each revolute joint on the chain from the palm
        # to this link moves the patch origin by axis x (origin - joint) and turns it by axis.
        jacobian = np.zeros((6, len(hand.joints)))
        chain = link
        while chain >= 0:
            info = p.getJointInfo(hand.body, chain, physicsClientId=hand.client)
            joint_position, joint_rotation = self._frame(chain)
            axis = joint_rotation @ np.array(info[13])
            column = hand.joints.index(chain)
            jacobian[:3, column] = np.cross(axis, origin - joint_position)
            jacobian[3:, column] = axis
            chain = info[16]
        return FingertipReading(taxels=taxels, position=origin,
                                orientation=_matrix_quaternion(rotation @ _PATCH_IN_LINK),
                                jacobian=jacobian)

    def execute(self, pose: GraspPose, *, lift: bool = False) -> RobotReport:
        """Execute ``pose`` in the simulator and report what a robot would measure."""
        outcome = self.executor.execute(pose, lift=lift)
        reason = outcome.infeasible_reason
        fingertips: tuple[FingertipReading, ...] = ()
        if outcome.taxels is not None and outcome.failure is None:
            links = self.executor.hand_spec.distal_links
            fingertips = tuple(self._patch(link, outcome.taxels[finger])
                               for finger, link in enumerate(links))
        return RobotReport(
            fingertips=fingertips,
            joint_angles=outcome.joint_angles,
            reachable=outcome.feasible or reason == "workbench_collision",
            workbench_collision=reason == "workbench_collision",
            colliding_links=outcome.colliding_links,
            failure=outcome.failure,
            lift=outcome.lift,
            object_center=outcome.object_center,
            wall_time=outcome.wall_time,
        )
