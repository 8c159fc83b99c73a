"""A robot description's parts as the simulation takes them: the hand and the arm's spec.

The generated CLASH's hand is :class:`~graspbo.sim.hand.spec.HandSpec` and its arm the iiwa
of :class:`~graspbo.sim.arm.robot.ArmSpec`'s defaults (the paper's: the same trials as before
robots were data); a described hand is a :class:`~graspbo.robots.hand.DescribedHand`, and a
described arm the chain of its URDF from the base to the last moving link, written once as a
URDF part of its own into the cache, with the palm's frame in that link from the URDF's fixed
joints (or the description's ``hand_mount``) and the hand's palm frame.
"""

from __future__ import annotations

from graspbo.robots.description import RobotDescription
from graspbo.robots.hand import DescribedHand, write_urdf_part
from graspbo.robots.urdf_tree import RobotDescriptionError, UrdfTree
from graspbo.sim.arm.robot import ArmSpec
from graspbo.sim.hand.model import HandModel
from graspbo.sim.hand.spec import HandSpec


def robot_hand(description: RobotDescription) -> HandModel:
    """The hand of ``description``."""
    if description.hand.generated == "clash":
        return HandSpec()
    return DescribedHand.from_description(description)


def robot_arm(description: RobotDescription) -> ArmSpec:
    """The arm spec of ``description``.

    Raises
    ------
    RobotDescriptionError
        The robot has no arm (its hand is only free-floating).
    """
    arm = description.arm
    if arm is None:
        raise RobotDescriptionError(f"robot {description.name!r} has no arm: run it with "
                                    "--mode free")
    mount = dict(arm.mount)
    if arm.base is None or arm.tip is None:  # a generated hand on a whole-URDF arm
        return ArmSpec(urdf=str(arm.urdf), home=arm.home, **mount)
    hand = description.hand
    assert hand.root is not None and hand.palm is not None
    tree = UrdfTree(arm.urdf)
    chain = tree.chain(arm.base, arm.tip)
    last = max(index for index, joint in enumerate(chain) if joint.moving)
    flange = chain[last].child
    hand_root = (arm.hand_mount if arm.hand_mount is not None
                 else tree.chain_transform(arm.tip, hand.root))
    palm = tree.chain_transform(flange, arm.tip) @ hand_root @ hand.palm
    links = [arm.base, *(joint.child for joint in chain[: last + 1])]
    return ArmSpec(urdf=str(write_urdf_part(tree, links, description, "arm")), home=arm.home,
                   palm_frame=tuple(float(v) for v in palm.ravel()), **mount)


__all__ = ["robot_arm", "robot_hand"]
