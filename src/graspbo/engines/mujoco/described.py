"""A described hand as MJCF, converted from its own URDF part (never a hand-made copy).

:class:`graspbo.robots.hand.DescribedHand` carries the hand's subtree of its description's URDF
(:attr:`~graspbo.robots.hand.DescribedHand.urdf`, meshes by absolute path). Here it becomes
MuJoCo bodies the way PyBullet loads it (``URDF_MERGE_FIXED_LINKS``,
:func:`graspbo.sim.hand_body.load_hand`):

- every fixed link is merged into its nearest moving ancestor (or the root), its collision
  geometry put in that body's frame and its inertial added to the body's (masses summed,
  centres of mass weighted, inertia tensors moved by the parallel axis theorem), so MuJoCo
  body ``j`` is the child of hand joint ``j`` and the hand joints are the moving joints, in the
  description's order;
- a moving joint is a body at the URDF joint's origin in its parent's frame, its URDF link
  frame at the body's frame, with a ``hinge`` (revolute, continuous) or ``slide`` (prismatic)
  joint at the body's origin along the URDF axis, limited to the URDF range;
- the root link is the free ``palm`` body, whose frame is the description's palm frame
  (:attr:`~graspbo.robots.hand.DescribedHand.palm`), so a palm pose is where the palm frame
  lands: the root link's geoms, inertial and child joints sit at ``palm^-1`` of their URDF
  places;
- collision geometry: boxes, cylinders and spheres as primitives; a mesh (OBJ or STL) as one
  convex mesh per OBJ group (:func:`graspbo.sim.objects.parts.obj_groups`), as PyBullet
  loads a mesh of a moving link (a compound of one convex hull per group) and MuJoCo collides
  a mesh (its convex hull); the URDF's mesh ``scale`` applied;
- a link without ``<inertial>`` (and a merged body whose parts all have zero mass) gets
  MuJoCo's inertia from its geoms.

The closing actuators are those of the generated hand
(:func:`graspbo.engines.mujoco.mjcf.actuators_mjcf`: :class:`graspbo.sim.closing.ClosingLaw`'s
stiffness, damping and effort limit per joint toward the law's reference), without CLASH's
taxel sites unless the hand's pads carry patch frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspbo.engines.mujoco.model_names import (
    HAND_COLLISION,
    HAND_GROUP,
    PALM,
    PALM_TARGET,
    STIFF_TIME_CONSTANT,
    TAXEL_GROUP,
    TAXEL_HALF_THICKNESS,
)
from graspbo.robots.hand import DescribedHand
from graspbo.robots.urdf_tree import RobotDescriptionError, UrdfJoint, UrdfTree
from graspbo.sim.objects.parts import ConvexPart, _collision_parts
from graspbo.sim.tactile import TactileSpec
from graspbo.transforms import invert_transform, matrix_to_quaternion

#: Below this a merged body's mass counts as none, kg.
MIN_MASS = 1e-9


def _numbers(values: object) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(values, dtype=float).ravel())


def _quat(rotation: np.ndarray) -> str:
    x, y, z, w = matrix_to_quaternion(rotation)
    return _numbers([w, x, y, z])


@dataclass
class _Body:
    """One MuJoCo body of the hand: a moving link (or the root) with its merged fixed links."""

    link: str
    joint: UrdfJoint | None
    #: The body's frame in its parent body's frame.
    frame: np.ndarray
    #: (link, that link's frame in this body's frame) of every link merged here.
    members: list[tuple[str, np.ndarray]] = field(default_factory=list)
    children: list[_Body] = field(default_factory=list)


def _bodies(tree: UrdfTree, hand: DescribedHand) -> _Body:
    """The hand's body tree: the root link as the palm body (its frame the palm frame), every
    moving joint's child a body of its own, fixed links merged into their moving parent."""
    root = _Body(tree.root, None, np.eye(4))
    to_palm = invert_transform(hand.palm)

    def grow(body: _Body, link: str, in_body: np.ndarray) -> None:
        body.members.append((link, in_body))
        for joint in tree.joints.values():
            if joint.parent != link:
                continue
            frame = in_body @ joint.origin
            if joint.moving:
                child = _Body(joint.child, joint, frame)
                body.children.append(child)
                grow(child, joint.child, np.eye(4))
            else:
                grow(body, joint.child, frame)

    grow(root, tree.root, to_palm)
    return root


def _inertial(tree: UrdfTree, members: list[tuple[str, np.ndarray]]) -> str:
    """The merged ``<inertial>`` of a body's links ('' when none has mass: MuJoCo then takes
    the inertia from the geoms)."""
    total, centre, tensor = tree.mass_properties(members, min_mass=MIN_MASS)
    if total <= 0.0:
        return ""
    full = [tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2]]
    return (f'<inertial pos="{_numbers(centre)}" mass="{total:.9g}" '
            f'fullinertia="{_numbers(full)}"/>')


@dataclass
class _Writer:
    """Writes the bodies' MJCF and collects their mesh assets."""

    tree: UrdfTree
    friction: float
    assets: list[str] = field(default_factory=list)
    geom_count: int = 0

    def geoms(self, body: str, members: list[tuple[str, np.ndarray]]) -> str:
        text = []
        for link, frame in members:
            for collision in self.tree.links[link].iter("collision"):
                for part in _collision_parts(collision, 1.0, Path("/")):
                    text.append(self._geom(body, part, frame))
        return "".join(text)

    def _geom(self, body: str, part: ConvexPart, frame: np.ndarray) -> str:
        name = f"{body}_geom{self.geom_count}"
        self.geom_count += 1
        rotation = frame[:3, :3] @ part.rotation
        position = frame[:3, :3] @ part.position + frame[:3, 3]
        common = (f'name="{name}" group="{HAND_GROUP}" {HAND_COLLISION} '
                  f'pos="{_numbers(position)}" quat="{_quat(rotation)}" '
                  f'friction="{self.friction:.9g} 0 0" rgba="0.55 0.55 0.6 1"')
        if part.kind == "mesh":
            self.assets.append(f'<mesh name="{name}" vertex="{_numbers(part.vertices)}"/>')
            return f'<geom type="mesh" mesh="{name}" {common}/>'
        return f'<geom type="{part.kind}" size="{_numbers(part.size)}" {common}/>'


def _joint(joint: UrdfJoint) -> str:
    kind = "slide" if joint.kind == "prismatic" else "hinge"
    limited = (joint.kind != "continuous" and joint.lower is not None
               and joint.upper is not None)
    limits = (f'range="{joint.lower:.9g} {joint.upper:.9g}" '
              f'solreflimit="{STIFF_TIME_CONSTANT:.9g} 1"' if limited else 'limited="false"')
    return (f'<joint name="{joint.name}" type="{kind}" axis="{_numbers(joint.axis)}" '
            f"{limits}/>")


def _taxel_sites(hand: DescribedHand, tactile: TactileSpec, body: _Body,
                 links: dict[str, int]) -> str:
    """The taxel sites of the pad carried by ``body`` (none without patch frames)."""
    if hand.pad_frames is None or body.link not in links:
        return ""
    index = links[body.link]
    sites = []
    for finger, pad in enumerate(hand.distal_links):
        if pad != index:
            continue
        patch = hand.pad_frames[finger]
        centres = tactile.pad_taxels(hand, finger)
        half = 0.45 * tactile.pitch
        for r in range(tactile.rows):
            for c in range(tactile.cols):
                sites.append(f'<site name="{body.link}_taxel_{finger}_{r}_{c}" type="box" '
                             f'group="{TAXEL_GROUP}" pos="{_numbers(centres[r, c])}" '
                             f'quat="{_quat(patch[:3, :3])}" '
                             f'size="{TAXEL_HALF_THICKNESS:.9g} {half:.9g} {half:.9g}" '
                             'rgba="0.9 0.9 0.2 1"/>')
    return "".join(sites)


def described_hand_mjcf(hand: DescribedHand, tactile: TactileSpec,
                        position: np.ndarray) -> tuple[str, str]:
    """The mesh assets and the bodies (the palm frame at ``position``, world axes, welded to
    the mocap target) of a described hand, for ``<asset>`` and ``<worldbody>``.

    Raises
    ------
    RobotDescriptionError
        The hand's URDF part cannot be read, a mesh of it is missing, or its moving joints
        are not the hand's joints in the hand's order.
    """
    tree = UrdfTree(hand.urdf)
    root = _bodies(tree, hand)
    order: list[str] = []

    def walk(body: _Body) -> None:
        for child in body.children:
            assert child.joint is not None
            order.append(child.joint.name)
            walk(child)

    walk(root)
    if tuple(order) != hand.joint_names:
        raise RobotDescriptionError(f"the MuJoCo hand has joints {order}, its description "
                                    f"{list(hand.joint_names)}")
    writer = _Writer(tree, hand.lateral_friction)
    links = {name: index for index, name in enumerate(hand.link_names)}

    def write(body: _Body) -> str:
        name = PALM if body.joint is None else body.link
        inner = "".join(write(child) for child in body.children)
        joint = "" if body.joint is None else _joint(body.joint)
        return (f'<body name="{name}" pos="{_numbers(body.frame[:3, 3])}" '
                f'quat="{_quat(body.frame[:3, :3])}">{joint}'
                f"{_inertial(tree, body.members)}{writer.geoms(name, body.members)}"
                f"{_taxel_sites(hand, tactile, body, links)}{inner}</body>")

    fingers = "".join(write(child) for child in root.children)
    where = _numbers(position)
    palm = (f'<body name="{PALM_TARGET}" mocap="true" pos="{where}"/>'
            f'<body name="{PALM}" pos="{where}" gravcomp="1">'
            f'<freejoint name="{PALM}"/>{_inertial(tree, root.members)}'
            f"{writer.geoms(PALM, root.members)}{fingers}</body>")
    return "".join(writer.assets), palm


__all__ = ["described_hand_mjcf"]
