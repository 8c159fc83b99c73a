"""PyBullet, imported quietly on first use, and names for the fields of its query tuples.

Sim modules that call PyBullet import it from here (``from graspbo.sim.bullet import pybullet
as p``), so it is loaded when the first such module is, with the build-time banner its import
prints on stderr silenced; ``import graspbo.sim`` alone does not load it.

The constants index the tuples PyBullet returns (see the PyBullet Quickstart Guide).
"""

from __future__ import annotations

from graspbo.sim.console import redirect_fd

with redirect_fd(2):
    import pybullet

__all__ = [
    "CONTACT_DISTANCE",
    "CONTACT_FRICTION_1",
    "CONTACT_FRICTION_2",
    "CONTACT_FRICTION_DIR_1",
    "CONTACT_FRICTION_DIR_2",
    "CONTACT_LINK_A",
    "CONTACT_LINK_B",
    "CONTACT_NORMAL_FORCE",
    "CONTACT_NORMAL_ON_B",
    "CONTACT_POSITION_ON_A",
    "CONTACT_POSITION_ON_B",
    "JOINT_NAME",
    "JOINT_POSITION",
    "LINK_FRAME_ORIENTATION",
    "LINK_FRAME_POSITION",
    "pybullet",
]

# --- rows of getContactPoints and getClosestPoints -------------------------------------------
#: Link index on body A (-1 for the base).
CONTACT_LINK_A = 3
#: Link index on body B (-1 for the base).
CONTACT_LINK_B = 4
#: Contact position on body A, world frame.
CONTACT_POSITION_ON_A = 5
#: Contact position on body B, world frame.
CONTACT_POSITION_ON_B = 6
#: Contact normal on body B, pointing toward body A.
CONTACT_NORMAL_ON_B = 7
#: Signed distance of the two points, negative when penetrating.
CONTACT_DISTANCE = 8
#: Normal force applied during the last step.
CONTACT_NORMAL_FORCE = 9
#: Lateral friction force along the first friction direction.
CONTACT_FRICTION_1 = 10
#: The first lateral friction direction.
CONTACT_FRICTION_DIR_1 = 11
#: Lateral friction force along the second friction direction.
CONTACT_FRICTION_2 = 12
#: The second lateral friction direction.
CONTACT_FRICTION_DIR_2 = 13

# --- getLinkState -----------------------------------------------------------------------------
#: World position of the link's URDF frame.
LINK_FRAME_POSITION = 4
#: World orientation (quaternion x, y, z, w) of the link's URDF frame.
LINK_FRAME_ORIENTATION = 5

# --- getJointInfo and getJointState(s) ---------------------------------------------------------
#: getJointInfo: the joint's name (bytes).
JOINT_NAME = 1
#: getJointState: the joint's position.
JOINT_POSITION = 0
