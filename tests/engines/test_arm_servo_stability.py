"""The arm's servos hold the hand as still as the free hand's weld: in MuJoCo every arm joint's
servo is resolved by the time step, and a grasp that lifts with the free hand lifts on the arm
in both engines."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from graspbo.engines.mujoco.executor import MujocoExecutor
from graspbo.engines.mujoco.mounts import MujocoArmMount
from graspbo.outcome import GraspPose
from graspbo.sim.executor import top_grasp_pose
from graspbo.world import ObjectSpec, RobotSpec, WorldSpec, build_world

pytestmark = pytest.mark.slow

#: A power drill answer of an arm run (seed 4) that lifts with the free hand in both engines;
#: before the arm joints had a rotor inertia, MuJoCo's arm threw the drill out of this grasp.
DRILL_POSE = GraspPose(position=[-0.02306, 0.016363, 0.201089],
                       orientation=[0.727501, 0.680328, -0.05567, 0.069261])


def reflected_inertia(model: mujoco.MjModel, data: mujoco.MjData, mount: MujocoArmMount,
                      ) -> np.ndarray:
    """Inertia each arm joint moves, kg·m²: its own row of the mass matrix (links and
    armature) plus the hand welded to the flange, as a rigid body through the joint's
    Jacobian columns."""
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    dofs = mount.arm.dofs
    inertia = np.diag(full)[dofs].copy()
    palm = mount.scene.palm_body
    for body in range(model.nbody):
        if model.body_rootid[body] != model.body_rootid[palm]:
            continue
        linear, angular = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, linear, angular, data.xipos[body], mount.arm.flange)
        rotation = data.ximat[body].reshape(3, 3)
        tensor = rotation @ np.diag(model.body_inertia[body]) @ rotation.T
        inertia += model.body_mass[body] * (linear[:, dofs] ** 2).sum(axis=0)
        inertia += np.einsum("ij,ik,kj->j", angular[:, dofs], tensor, angular[:, dofs])
    return inertia


def test_every_arm_servo_is_resolved_by_the_step(ycb_dir: Path) -> None:
    world = build_world(WorldSpec(ObjectSpec("chips_can", ycb_dir=str(ycb_dir)),
                                  RobotSpec(mount="arm"), engine="mujoco"))
    with world:
        assert isinstance(world, MujocoExecutor) and isinstance(world.mount, MujocoArmMount)
        pose = top_grasp_pose(world, roll=0.4)  # type: ignore[arg-type]
        assert world.check(pose) is None  # the gate leaves the arm at the grasp
        model, data = world.scene.model, world.scene.data
        mujoco.mj_forward(model, data)
        inertia = reflected_inertia(model, data, world.mount)
        stiffness = model.actuator_gainprm[world.mount.arm.actuators, 0]
        # explicit integration of a spring is unstable from omega * dt = 2 and rings well
        # before; a quarter of that leaves room for the grasp's contacts
        assert np.all(np.sqrt(stiffness / inertia) * model.opt.timestep <= 0.5)
        # the wrist carries little more than the hand: the bound is the armature's doing
        assert inertia[-1] < 2.0 * model.dof_armature[world.mount.arm.dofs[-1]]


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_grasp_the_free_hand_lifts_lifts_on_the_arm(ycb_dir: Path, engine: str) -> None:
    lifts, moved = {}, {}
    for mount in ("free", "arm"):
        world = build_world(WorldSpec(ObjectSpec("power_drill", ycb_dir=str(ycb_dir)),
                                      RobotSpec(mount=mount),  # type: ignore[arg-type]
                                      engine=engine))  # type: ignore[arg-type]
        with world:
            assert world.check(DRILL_POSE) is None
            closed = world.execute(DRILL_POSE)
            assert closed.failure is None, closed.failure
            moved[mount] = closed.object_displacement
            lifts[mount] = world.lift(DRILL_POSE)
    assert lifts["free"].success, lifts["free"]
    assert lifts["arm"].success, lifts["arm"]
    # closing on the arm moves the drill no more than closing with the free hand does
    assert moved["arm"] < moved["free"] + 0.01
