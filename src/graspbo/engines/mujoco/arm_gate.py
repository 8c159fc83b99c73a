"""The feasibility gate of the arm in MuJoCo: the PyBullet gate's order and reasons, MuJoCo's
collision verdicts.

:class:`MujocoGate` is :class:`graspbo.sim.arm.feasibility.FeasibilityGate` (capability map,
then the hand sunk into the workbench, then the inverse kinematics' solutions in seed order,
each checked for workbench and self collisions and on its approach) with every collision
question put to the MuJoCo scene: the IK arm (engine-neutral kinematics, its own kinematic
client) says where the joints are, and :class:`~graspbo.engines.mujoco.arm.MujocoArm` puts the
scene's arm there and answers.
"""

from __future__ import annotations

import numpy as np

from graspbo.engines.mujoco.arm import MujocoArm
from graspbo.sim.arm.capability_map import CapabilityMap
from graspbo.sim.arm.feasibility import FeasibilityGate, FeasibilitySettings
from graspbo.sim.arm.robot import Arm


def hand_reach(arm: MujocoArm) -> float:
    """Largest distance from the palm origin to a corner of one of the hand's boxes, metres
    (the hand as the scene holds it now)."""
    scene = arm.scene
    model, data = scene.model, scene.data
    origin = data.xpos[scene.palm_body]
    reach = 0.0
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    for geom in arm.hand_geoms:
        corners = model.geom_aabb[geom, :3] + signs * model.geom_aabb[geom, 3:]
        world = corners @ data.geom_xmat[geom].reshape(3, 3).T + data.geom_xpos[geom]
        reach = max(reach, float(np.linalg.norm(world - origin, axis=1).max()))
    return reach


class MujocoGate(FeasibilityGate):
    """The gate of the arm in a MuJoCo scene.

    Parameters
    ----------
    ik : Arm
        The arm's inverse kinematics (a PyBullet kinematic client holding the same URDF).
    capability_map : CapabilityMap
        The arm's map (the PyBullet arm's: the same arm, mount and palm mount).
    arm : MujocoArm
        The scene's arm, where the collisions are found.
    settings : FeasibilitySettings
        Threshold, stand-off and steps.
    """

    def __init__(self, ik: Arm, capability_map: CapabilityMap, arm: MujocoArm,
                 settings: FeasibilitySettings | None = None) -> None:
        super().__init__(ik, capability_map, [], settings)
        self.mujoco_arm = arm
        arm.set_configuration(ik.joint_angles())
        self.ik_slack = ik.spec.position_tolerance + ik.spec.angle_tolerance * hand_reach(arm)

    def place_hand(self) -> None:
        """Put the scene's arm in the IK arm's configuration, the palm on its flange."""
        self.mujoco_arm.set_configuration(self.arm.joint_angles())

    def touches_workbench(self) -> bool:
        """True when the arm (above its base) or the hand touches the table or the pedestal."""
        return self.mujoco_arm.touches_workbench()

    def _hand_sinks_into_workbench_at(self, frame: np.ndarray) -> bool:
        """True when the hand alone, its palm at ``frame``, penetrates the workbench deeper
        than the IK tolerance can move any point of it."""
        self.mujoco_arm.put_hand(frame)
        return self.mujoco_arm.hand_sinks_into_workbench(self.ik_slack)

    def in_self_collision(self) -> bool:
        """True when arm links touch each other, or the hand an arm link but the flange's."""
        return self.mujoco_arm.in_self_collision()


__all__ = ["MujocoGate", "hand_reach"]
