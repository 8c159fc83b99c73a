"""Names, geom groups, collision bits and time constants every part of the MuJoCo model shares
(the generated hand's :mod:`~graspbo.engines.mujoco.mjcf`, the described hand's
:mod:`~graspbo.engines.mujoco.described`)."""

from __future__ import annotations

#: Geom groups: what the ray queries and the renderer tell apart.
TABLE_GROUP, OBJECT_GROUP, HAND_GROUP, TAXEL_GROUP = 0, 1, 2, 3
#: Name of the object's body and free joint, the palm's, and the mocap body holding the palm.
OBJECT, PALM, PALM_TARGET = "object", "palm", "palm_target"
#: Collision bits of the hand's geoms: they collide with the object and the table (bit 1) but
#: not with each other, as PyBullet loads the hand (no self-collision).
HAND_COLLISION = 'contype="2" conaffinity="1"'
#: Time constant of the weld holding the palm and of the joint limits, seconds (two steps of the
#: default time step: as stiff as MuJoCo's soft constraints go stably).
STIFF_TIME_CONSTANT = 0.004
#: Half thickness of a taxel site (drawn on the pad's face), metres.
TAXEL_HALF_THICKNESS = 5e-4

__all__ = [
    "HAND_COLLISION",
    "HAND_GROUP",
    "OBJECT",
    "OBJECT_GROUP",
    "PALM",
    "PALM_TARGET",
    "STIFF_TIME_CONSTANT",
    "TABLE_GROUP",
    "TAXEL_GROUP",
    "TAXEL_HALF_THICKNESS",
]
