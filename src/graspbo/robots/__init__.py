"""Robots as data: a TOML description beside a URDF names a hand, its closing and its arm.

:func:`describe_robot` reads a built-in robot (:func:`builtin_robots`: the paper's CLASH on the
KUKA iiwa, the Franka Panda with its gripper, the PR2 gripper) or a user's file;
:class:`DescribedHand` is a described hand in the form the simulation reads a hand. Pure data
and URDF parsing: nothing here imports a simulator.
"""

from graspbo.robots.catalogue import DEFAULT_ROBOT, builtin_robots, describe_robot, robot_source
from graspbo.robots.description import RobotDescription, load_description
from graspbo.robots.hand import DescribedHand
from graspbo.robots.urdf_tree import RobotDescriptionError, UrdfTree

__all__ = [
    "DEFAULT_ROBOT",
    "DescribedHand",
    "RobotDescription",
    "RobotDescriptionError",
    "UrdfTree",
    "builtin_robots",
    "describe_robot",
    "load_description",
    "robot_source",
]
