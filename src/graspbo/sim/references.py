"""The metric references of a simulated object and hand, computed once and cached.

- The object's surface is sampled by ray tests from a sphere around it toward its centre of
  mass (what the rays hit first; the face resting on the table is out of reach, as it is for
  the hand); :func:`graspbo.grasp.normalization.surface_triple_references` then gives the best
  isotropy, epsilon, volume, gravity support and transport resistance of three-contact grasps
  on it.
- The hand's uniformity reference is the largest sigma_min / sigma_max of one finger's contact
  Jacobian over the finger's joint range and the points of its tactile pad.

Both are cached by a hash of everything they depend on (the sampled surface, the friction
model; the hand spec), so a second run on the same object and hand costs nothing.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from pathlib import Path

import numpy as np

from graspbo.cache import cache_dir
from graspbo.files import atomic_write
from graspbo.grasp.contact import Contact
from graspbo.grasp.metrics import uniformity
from graspbo.grasp.normalization import (
    DEFAULT_TRIPLES,
    MetricReferences,
    surface_triple_references,
)
from graspbo.sim.arm.capability_map import fibonacci_directions
from graspbo.sim.bullet import LINK_FRAME_ORIENTATION, LINK_FRAME_POSITION
from graspbo.sim.bullet import pybullet as p
from graspbo.sim.contacts import contact_jacobian
from graspbo.sim.scene import Scene
from graspbo.sim.tactile import TactileSpec
from graspbo.transforms import quaternion_to_matrix

#: Ray directions (Fibonacci sphere) of the surface sample.
SURFACE_RAYS = 1024
#: Finger configurations per joint axis of the uniformity reference's grid.
FINGER_GRID = 12
#: Index of the hit body, position and normal in a ``rayTestBatch`` row.
RAY_BODY, RAY_POSITION, RAY_NORMAL = 0, 3, 4
#: Version of the reference computation (part of the cache key).
REFERENCE_VERSION = 4


def sample_surface(scene: Scene, n_rays: int = SURFACE_RAYS) -> tuple[np.ndarray, np.ndarray]:
    """Points of the settled object's surface and their inward normals, world frame.

    The scene is restored first (the hand parked far away); rays run from a sphere of twice the
    object's radius toward its centre of mass, and only hits on the object are kept.

    Returns
    -------
    points, normals : ndarray, shape (m, 3)
    """
    scene.restore()
    center = scene.object_center
    directions = fibonacci_directions(n_rays)
    starts = center + 2.0 * scene.torque_scale * directions
    rows = p.rayTestBatch(starts.tolist(), [center.tolist()] * n_rays,
                          physicsClientId=scene.client)
    hits = [row for row in rows if row[RAY_BODY] == scene.object]
    points = np.array([row[RAY_POSITION] for row in hits]).reshape(-1, 3)
    normals = -np.array([row[RAY_NORMAL] for row in hits]).reshape(-1, 3)
    return points, normals


def finger_uniformity_reference(scene: Scene, tactile: TactileSpec | None = None,
                                grid: int = FINGER_GRID) -> float:
    """Largest uniformity of a single pad contact over the first finger's joint range.

    The ratio of a stacked multi-finger Jacobian never exceeds the best single-finger ratio, so
    this bounds the ``uni`` of every grasp of the hand. The hand is left at its saved state.
    """
    spec = scene.hand_spec
    hand = scene.hand
    link = spec.distal_links[0]
    if spec.has_taxels:
        centres = (tactile or TactileSpec()).pad_taxels(spec, 0).reshape(-1, 3)
    else:
        centres = np.zeros((1, 3))  # no patch: the pad link's origin
    lower, upper = spec.lower_limits, spec.upper_limits
    joints = [j for j in hand.joints if spec.link_finger(j) == 0]
    best = 0.0
    scene.restore()
    # A canonical palm pose: PyBullet transforms contact points in single precision, so the
    # value would otherwise depend (in its 7th digit) on where the scene parked the hand.
    hand.reset_palm(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0]))
    for values in itertools.product(*(np.linspace(lower[j], upper[j], grid) for j in joints)):
        angles = spec.preshape_angles.copy()
        angles[joints] = values
        hand.reset_joints(angles)
        state = p.getLinkState(hand.body, link, computeForwardKinematics=1,
                               physicsClientId=scene.client)
        rotation = quaternion_to_matrix(state[LINK_FRAME_ORIENTATION])
        for local in centres:
            point = np.array(state[LINK_FRAME_POSITION]) + rotation @ local
            contact = Contact(position=point, normal=np.array([0.0, 0.0, 1.0]), force=1.0,
                              finger=0, link=spec.link_name(link))
            jacobian = contact_jacobian(hand, [contact])
            best = max(best, uniformity(jacobian, 1))
    scene.restore()
    return best


def _key(*parts: object) -> str:
    digest = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            digest.update(np.ascontiguousarray(np.round(part, 9), dtype=np.float64).tobytes())
        else:
            digest.update(json.dumps(part, sort_keys=True, default=str).encode())
    return digest.hexdigest()[:24]


def _cached(path: Path) -> dict[str, float] | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def scene_references(scene: Scene, *, mu: float, edges: int,
                     n_triples: int = DEFAULT_TRIPLES) -> MetricReferences:
    """The metric references of the scene's object and hand (cached).

    Parameters
    ----------
    scene : Scene
        The settled scene (its state saved).
    mu, edges : float, int
        The friction model the evaluation uses.
    n_triples : int
        Surface triples sampled for the object's references.
    """
    directory = cache_dir() / "references"
    points, normals = sample_surface(scene)
    if len(points) < 3:
        raise ValueError(f"the rays hit the object {scene.model.label!r} fewer than 3 times: "
                         "it is too small or not where its bounds say")
    object_path = directory / (_key(REFERENCE_VERSION, points, normals, scene.object_center,
                                    scene.torque_scale, mu, edges, n_triples) + ".json")
    triple = _cached(object_path)
    if triple is None:
        best = surface_triple_references(points, normals, center=scene.object_center,
                                         torque_scale=scene.torque_scale, mu=mu, edges=edges,
                                         n_triples=n_triples)
        triple = {"iso": best.iso, "eps": best.eps, "vol": best.vol, "sup": best.sup,
                  "res": best.res, "n_force_closure": best.n_force_closure}
        atomic_write(object_path, json.dumps(triple))
    hand_path = directory / ("hand-" + _key(REFERENCE_VERSION, repr(scene.hand_spec)) + ".json")
    hand = _cached(hand_path)
    if hand is None:
        hand = {"uni": finger_uniformity_reference(scene)}
        atomic_write(hand_path, json.dumps(hand))
    return MetricReferences(
        iso=triple["iso"], eps=triple["eps"], vol=triple["vol"], uni=hand["uni"],
        sup=triple["sup"], res=triple["res"],
        source=(f"best of {n_triples} surface contact triples of {scene.model.label} "
                f"({len(points)} ray hits; mu {mu}, {edges} cone edges); uni: the hand's "
                "single-finger kinematic maximum"),
    )


__all__ = ["finger_uniformity_reference", "sample_surface", "scene_references"]
