"""Fixed references that normalize the grasp metrics to [0, 1].

The paper normalizes its metrics "between 0 and 1" without giving formulas. Here every metric is
divided by a reference decided before any optimization, then clipped to [0, 1]:

- ``iso``, ``eps``, ``vol``, ``sup`` and ``res``: the best raw value over random three-contact
  triples on the object's surface (:func:`surface_triple_references`): how good a
  three-fingertip grasp of this object can be, whatever the hand. Simox GraspStudio's
  whole-surface object wrench space is the other common reference; on three-fingertip grasps it
  keeps eps below 0.13 and vol below 0.005, so no grasp could reach the paper's 0.5 threshold
  with it.
- ``uni``: the hand's kinematic maximum of sigma_min / sigma_max of one finger's contact
  Jacobian (for a hand whose fingers are separate chains the ratio of the stacked Jacobian cannot
  exceed it), computed from the hand's kinematics by the simulator.

A grasp found by an optimizer can approach but rarely reach a reference, so the normalized
values keep telling good grasps apart (no saturation). The raw values are kept next to the
normalized ones, so a user can renormalize. Without references (:data:`RAW_REFERENCES`) the
metrics are the raw values.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from graspbo.grasp.gws import wrench_space
from graspbo.grasp.resistance import transport_resistance
from graspbo.grasp.tolerances import DEFAULT_CLOSURE_MARGIN
from graspbo.grasp.wrench import grasp_matrix, primitive_wrenches

#: Contact triples sampled on an object's surface for its references (about 3.5 ms each).
DEFAULT_TRIPLES = 1000
#: Contact triples of a bounding box's references (a coarser stand-in for a surface).
BOX_TRIPLES = 300


@dataclass(frozen=True)
class MetricReferences:
    """Raw values of the metrics that map to 1.

    Parameters
    ----------
    iso, eps, vol, uni : float
        Positive references of the isotropy index, the epsilon quality (scaled wrench units),
        the 6-D GWS volume and the uniformity.
    sup : float
        Positive reference of the gravity support (scaled wrench units); 1, the raw value, when
        a producer gives none (a support cannot exceed ``sqrt(1 + mu^2)``).
    res : float
        Positive reference of the transport resistance (scaled wrench units); 1, the raw value,
        when a producer gives none (it cannot exceed the support).
    source : str
        Where the references come from (recorded with a run).

    Raises
    ------
    ValueError
        For a reference that is not finite and positive.
    """

    iso: float
    eps: float
    vol: float
    uni: float
    sup: float = 1.0
    res: float = 1.0
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("iso", "eps", "vol", "uni", "sup", "res"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
                raise ValueError(f"MetricReferences.{name} must be finite and positive, "
                                 f"got {value!r}")

    def normalize(self, name: str, raw: float) -> float:
        """``min(1, raw / reference)`` of metric ``name``."""
        return float(min(1.0, max(0.0, raw) / float(getattr(self, name))))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (inverse: :meth:`from_dict`)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> MetricReferences:
        """Rebuild from :meth:`as_dict` output."""
        return cls(iso=float(data["iso"]), eps=float(data["eps"]), vol=float(data["vol"]),
                   uni=float(data["uni"]), sup=float(data.get("sup", 1.0)),
                   res=float(data.get("res", 1.0)), source=str(data.get("source", "")))


#: References of 1: the normalized metrics are the raw values (clipped to [0, 1]).
RAW_REFERENCES = MetricReferences(1.0, 1.0, 1.0, 1.0, 1.0, 1.0,
                                  source="raw values (no normalization)")


@dataclass(frozen=True)
class TripleBest:
    """Best raw values of random contact triples on a surface (the references' source)."""

    iso: float
    eps: float
    vol: float
    n_triples: int
    n_force_closure: int
    sup: float = 0.0
    res: float = 0.0


def surface_triple_references(
    points: npt.ArrayLike,
    normals: npt.ArrayLike,
    *,
    center: npt.ArrayLike,
    torque_scale: float,
    mu: float,
    edges: int,
    n_triples: int = DEFAULT_TRIPLES,
    seed: int = 0,
    margin: float = DEFAULT_CLOSURE_MARGIN,
) -> TripleBest:
    """Best isotropy, epsilon, volume, gravity support and transport resistance over random
    triples of surface contacts.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Points on the object's surface, world frame, metres (n >= 3).
    normals : array_like, shape (n, 3)
        Inward unit surface normals at the points.
    center : array_like, shape (3,)
        The object's centre of mass.
    torque_scale : float
        The object's maximum radius, metres (as the metrics scale torques).
    mu : float
        Friction coefficient of the contact model.
    edges : int
        Edges of the linearized friction cone.
    n_triples : int
        Number of distinct random triples drawn.
    seed : int
        Seed of the draw.
    margin : float
        Force-closure margin (as in :func:`graspbo.grasp.grasp_metrics`).

    Raises
    ------
    ValueError
        For fewer than three points, mismatched shapes or non-finite input.
    """
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    c = np.asarray(center, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape != n.shape or len(p) < 3:
        raise ValueError(f"points and normals must be (n >= 3, 3) arrays, got {p.shape}, "
                         f"{n.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(n)) and np.all(np.isfinite(c))):
        raise ValueError("surface points, normals and centre must be finite")
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    rng = np.random.default_rng(seed)
    triples = np.array([rng.choice(len(p), size=3, replace=False) for _ in range(n_triples)])
    best_iso = best_eps = best_vol = best_sup = best_res = 0.0
    closing = 0
    for triple in triples:
        positions, inward = p[triple], n[triple]
        with np.errstate(all="ignore"):
            matrix = grasp_matrix(positions, inward, center=c, torque_scale=torque_scale)
            singular = np.linalg.svd(matrix, compute_uv=False)
            wrenches = primitive_wrenches(positions, inward, mu=mu, edges=edges, center=c,
                                          torque_scale=torque_scale)
        if singular[0] > 0.0 and np.isfinite(singular).all():
            best_iso = max(best_iso, float(singular[-1] / singular[0]))
        space = wrench_space(wrenches, margin=margin)
        best_vol = max(best_vol, float(space.volume))
        if space.force_closure:
            closing += 1
            best_eps = max(best_eps, float(space.epsilon))
            best_sup = max(best_sup, float(space.support))
            best_res = max(best_res, transport_resistance(wrenches))
    return TripleBest(best_iso, best_eps, best_vol, int(n_triples), closing, best_sup, best_res)


def box_surface(lower: npt.ArrayLike, upper: npt.ArrayLike, n_per_face: int = 64,
                seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Random points on the side and top faces of a box, with inward normals.

    The bottom face rests on the support and cannot be touched. For a producer that knows only
    an object's bounding box (a real robot), this stands in for its surface.

    Returns
    -------
    points, normals : ndarray, shape (5 n_per_face, 3)
    """
    low, high = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    rng = np.random.default_rng(seed)
    points, normals = [], []
    for axis in range(3):
        for side, value in ((-1.0, low[axis]), (1.0, high[axis])):
            if axis == 2 and side < 0:
                continue
            sample = low + rng.uniform(size=(n_per_face, 3)) * (high - low)
            sample[:, axis] = value
            inward = np.zeros((n_per_face, 3))
            inward[:, axis] = -side
            points.append(sample)
            normals.append(inward)
    return np.concatenate(points), np.concatenate(normals)


@lru_cache(maxsize=64)
def _box_references(lower: tuple[float, ...], upper: tuple[float, ...],
                    center: tuple[float, ...], torque_scale: float, mu: float, edges: int,
                    uni: float) -> MetricReferences:
    points, normals = box_surface(lower, upper)
    best = surface_triple_references(points, normals, center=center, torque_scale=torque_scale,
                                     mu=mu, edges=edges, n_triples=BOX_TRIPLES)
    return MetricReferences(
        iso=best.iso, eps=best.eps, vol=best.vol, uni=uni, sup=best.sup, res=best.res,
        source=(f"best of {BOX_TRIPLES} contact triples on the bounding box's side and top "
                f"faces (mu {mu}, {edges} cone edges); uni reference {uni}"),
    )


def box_references(lower: npt.ArrayLike, upper: npt.ArrayLike, center: npt.ArrayLike, *,
                   torque_scale: float, mu: float, edges: int,
                   uni: float = 1.0) -> MetricReferences:
    """References from an object's bounding box alone (what a real robot may know of it).

    ``uni`` is the hand's uniformity reference (its kinematic maximum when known; 1 keeps the
    raw ratio). Cached per box and friction model.
    """
    def key(values: npt.ArrayLike) -> tuple[float, ...]:
        return tuple(float(v) for v in np.asarray(values, dtype=float).reshape(-1))

    return _box_references(key(lower), key(upper), key(center), float(torque_scale),
                           float(mu), int(edges), float(uni))


__all__ = [
    "BOX_TRIPLES",
    "DEFAULT_TRIPLES",
    "RAW_REFERENCES",
    "MetricReferences",
    "TripleBest",
    "box_references",
    "box_surface",
    "surface_triple_references",
]
