"""The arm in a MuJoCo scene: its joints, servos and collision queries.

:class:`MujocoArm` puts the arm of a scene built with an arm
(:mod:`graspbo.engines.mujoco.arm_model`) in a configuration without stepping (the palm moved
to the flange with it), servos it, and answers the collision questions of the feasibility gate
and the arm mount from MuJoCo's own collision detection: arm or hand against the workbench
(table and pedestal), arm links against each other or the hand, arm against the object.
Arm link indices are PyBullet's (-1 the base link, then one per chain joint), so the verdicts
name the same links.
"""

from __future__ import annotations

import mujoco
import numpy as np

from graspbo.engines.mujoco.arm_model import ARM_PREFIX, PEDESTAL, flange_id, put_palm_on_flange
from graspbo.engines.mujoco.scene import MujocoScene, mujoco_quaternion
from graspbo.sim.arm.kinematics import SerialChain
from graspbo.transforms import matrix_to_quaternion


class MujocoArm:
    """The arm of ``scene`` (built with ``scene.arm_spec``).

    Parameters
    ----------
    scene : MujocoScene
        A scene built with an arm.
    """

    def __init__(self, scene: MujocoScene) -> None:
        if scene.arm_spec is None:
            raise ValueError("the scene has no arm")
        self.scene = scene
        self.spec = scene.arm_spec
        model = scene.model
        names = SerialChain.from_urdf(self.spec.urdf_path).joint_names
        joints = [model.joint(ARM_PREFIX + name) for name in names]
        self.qpos = np.array([joint.qposadr[0] for joint in joints])
        self.dofs = np.array([joint.dofadr[0] for joint in joints])
        self.actuators = np.array([model.actuator(ARM_PREFIX + name).id for name in names])
        self.flange = flange_id(model, self.spec)
        self.mount = self.spec.palm_mount(scene.hand_spec.palm_size[2])
        # arm body id -> PyBullet link index: the base link -1, then the body of each joint
        bodies = [int(model.jnt_bodyid[joint.id]) for joint in joints]
        links = {body: index for index, body in enumerate(bodies)}
        links[int(model.body_parentid[bodies[0]])] = -1
        self.link_of_geom = {g: links[int(model.geom_bodyid[g])] for g in range(model.ngeom)
                             if int(model.geom_bodyid[g]) in links}
        self.flange_link = len(joints) - 1
        self.workbench = frozenset({scene.table_geom, model.geom(PEDESTAL).id})
        self.hand_geoms = frozenset(scene.hand_links)

    # ------------------------------------------------------------------ configuration
    def set_configuration(self, q: np.ndarray) -> None:
        """Teleport the arm to ``q`` at rest with the palm on its flange, and detect the
        contacts of that configuration (no step)."""
        data = self.scene.data
        data.qpos[self.qpos] = q
        data.qvel[self.dofs] = 0.0
        put_palm_on_flange(self.scene.model, data, self.flange, self.mount)
        self.detect()

    def put_hand(self, frame: np.ndarray) -> None:
        """Teleport the palm alone to the world frame ``frame`` (4, 4) and detect contacts."""
        scene = self.scene
        address = scene.palm_qpos
        scene.data.qpos[address:address + 3] = frame[:3, 3]
        scene.data.qpos[address + 3:address + 7] = mujoco_quaternion(
            matrix_to_quaternion(frame[:3, :3]))
        mujoco.mj_kinematics(scene.model, scene.data)
        self.detect()

    def detect(self) -> None:
        """Update the contacts for the current positions without stepping."""
        model, data = self.scene.model, self.scene.data
        mujoco.mj_kinematics(model, data)
        mujoco.mj_collision(model, data)

    def hold(self, q: np.ndarray) -> None:
        """Servo the arm toward ``q``."""
        self.scene.data.ctrl[self.actuators] = q

    def joint_angles(self) -> np.ndarray:
        """The arm's joint angles now, radians."""
        return self.scene.data.qpos[self.qpos].copy()

    # ------------------------------------------------------------------ contact queries
    def _pairs(self) -> list[tuple[int, int, float]]:
        """(geom1, geom2, signed distance) of the current contacts."""
        data = self.scene.data
        return [(int(data.contact[i].geom1), int(data.contact[i].geom2),
                 float(data.contact[i].dist)) for i in range(data.ncon)]

    def _touching(self, first: frozenset[int], second: frozenset[int],
                  depth: float = 0.0) -> list[tuple[int, int]]:
        """(geom of ``first``, geom of ``second``) of the contacts between the two sets that
        penetrate by more than ``depth``."""
        found = []
        for a, b, dist in self._pairs():
            if dist > -depth:
                continue
            if a in first and b in second:
                found.append((a, b))
            elif b in first and a in second:
                found.append((b, a))
        return found

    def touches_workbench(self) -> bool:
        """True when the arm (above its base) or the hand touches the table or the pedestal."""
        arm = frozenset(g for g, link in self.link_of_geom.items() if link >= 0)
        return bool(self._touching(arm | self.hand_geoms, self.workbench))

    def hand_sinks_into_workbench(self, depth: float) -> bool:
        """True when the hand penetrates the table or the pedestal deeper than ``depth``."""
        return bool(self._touching(self.hand_geoms, self.workbench, depth))

    def in_self_collision(self) -> bool:
        """True when two arm links touch (MuJoCo leaves out parent and child), or the hand
        touches an arm link other than the flange link."""
        arm = frozenset(self.link_of_geom)
        for a, b in self._touching(arm, arm | self.hand_geoms):
            if b in self.hand_geoms and self.link_of_geom[a] == self.flange_link:
                continue
            return True
        return False

    def object_links(self, tolerance: float) -> list[int]:
        """Arm link indices penetrating the object by more than ``tolerance``."""
        hits = self._touching(frozenset(self.link_of_geom), self.scene.object_geoms, tolerance)
        return sorted({self.link_of_geom[a] for a, _ in hits})


__all__ = ["MujocoArm"]
