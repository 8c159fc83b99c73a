"""Force closure and the four grasp quality metrics of the paper, each normalized to [0, 1].

Scoring works on contact points only (no simulator or robot): it serves simulated contacts and a
real hand's tactile readings alike. Conventions follow GraspIt! and Roa & Suarez, "Grasp quality
measures: review and performance" (Autonomous Robots, 2015):

- hard-finger contacts with Coulomb friction ``mu``, the cone linearized with ``edges`` edges and
  a unit normal force per contact (the magnitude ``Contact.force`` does not enter the metrics);
- torques about the object centre ``center`` divided by ``torque_scale``, the object's maximum
  radius, so every wrench coordinate is a force;
- the L1 grasp wrench space (GWS): the convex hull of the union of all primitive wrenches.

Raw metrics:

- ``iso`` = sigma_min(G) / sigma_max(G) of the 6 x 3k grasp matrix (Kim et al. 2001), in [0, 1];
  0 when G has rank below 6.
- ``eps`` = d, the distance from the origin to the nearest GWS facet (Ferrari & Canny 1992), in
  scaled wrench units; 0 without force closure.
- ``vol`` = V, the 6-D GWS volume (Li & Sastry 1988); 0 when the GWS is not full-dimensional.
- ``uni`` = sigma_min(J) / sigma_max(J) of the hand Jacobian J from the finger joints to the
  contact points (Salisbury & Craig 1982, the "condition number of the hand Jacobian" variant of
  Roa & Suarez's uniformity of transformation: Roa's H = G^{+T} J is rank deficient for a hand
  whose flexion axes are all parallel, which makes the textbook Q_UT infinite); 0 without a
  Jacobian.

One more, not the paper's, kept beside its four and weighted 0 unless asked for:

- ``sup`` = the reach of the GWS from the origin along an upward force through the centre of mass
  (:attr:`graspbo.grasp.gws.WrenchSpace.support`), i.e. the object weight the grasp holds per
  unit of total normal force; 0 without force closure. It is Ferrari and Canny's distance taken
  along the one wrench a lift must resist instead of the worst direction (the task-wrench form
  of the measure, Borst, Fischer & Hirzinger 2004, with gravity as the task). The world's z axis
  points up, as in PyBullet and in the frame a robot adapter reports contacts in.
- ``res`` = the transport resistance (:mod:`graspbo.grasp.resistance`): the same reach taken in
  the worst of the six world axis directions (``+-x, +-y, +-z``) a carried object is loaded in,
  the force through the centre of mass the grasp resists in any direction of a transport per
  unit of total normal force; 0 without force closure. ``eps <= res <= sup``.

Each normalized metric is ``min(1, raw / reference)`` with fixed references decided before any
optimization (:class:`graspbo.grasp.normalization.MetricReferences`: the object's best
three-contact surface grasp and the hand's kinematic maximum); :class:`GraspMetrics` carries
both, so a grasp can be renormalized later.

``iso``, ``vol`` and ``uni`` are computed whether or not the grasp is in force closure; the
paper's evaluation sets the quality to 0 without force closure, which its evaluation function
does with :attr:`GraspMetrics.force_closure` (Q_f).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from graspbo.arrays import FloatArray
from graspbo.grasp.contact import Contact
from graspbo.grasp.gws import WrenchSpace, wrench_space
from graspbo.grasp.normalization import RAW_REFERENCES, MetricReferences
from graspbo.grasp.resistance import transport_resistance
from graspbo.grasp.tolerances import (
    DEFAULT_CLOSURE_MARGIN,
    DEFAULT_CONE_EDGES,
    IDLE_JOINT_TOLERANCE,
    RANK_TOLERANCE,
)
from graspbo.grasp.wrench import (
    contact_arrays,
    grasp_matrix,
    patch_radii,
    primitive_wrenches,
)


@dataclass(frozen=True)
class GraspMetrics:
    """Quality metrics of one grasp, normalized and raw.

    Attributes
    ----------
    iso, eps, vol, uni : float
        Grasp isotropy, largest-minimum resisted wrench, GWS volume and uniformity of the hand
        transformation, each normalized to [0, 1] by the references they were computed with.
    raw_iso, raw_eps, raw_vol, raw_uni : float
        The same metrics before normalization (module docstring).
    sup, raw_sup : float
        Gravity support, normalized and raw (module docstring).
    res, raw_res : float
        Transport resistance, normalized and raw (module docstring).
    force_closure : bool
        The origin lies strictly inside the grasp wrench space (Q_f of the paper).
    reason : str or None
        Why the grasp is not in force closure; ``None`` when it is.
    """

    iso: float
    eps: float
    vol: float
    uni: float
    force_closure: bool
    reason: str | None = None
    raw_iso: float = 0.0
    raw_eps: float = 0.0
    raw_vol: float = 0.0
    raw_uni: float = 0.0
    sup: float = 0.0
    raw_sup: float = 0.0
    res: float = 0.0
    raw_res: float = 0.0

    def as_dict(self) -> dict[str, float | bool | str | None]:
        """Plain dictionary of every field (JSON-serializable)."""
        return asdict(self)


def _check_model(mu: float, edges: int, center: object) -> FloatArray:
    if not np.isfinite(mu) or mu < 0.0:
        raise ValueError(f"friction coefficient mu must be finite and >= 0, got {mu}")
    if isinstance(edges, bool) or not isinstance(edges, int | np.integer) or edges < 3:
        raise ValueError(f"friction cone edges must be an integer >= 3, got {edges!r}")
    center_array = np.array(center, dtype=float).reshape(-1)
    if center_array.shape != (3,) or not np.all(np.isfinite(center_array)):
        raise ValueError(f"center must be a finite 3-vector, got {center!r}")
    return center_array


def _check_margin(margin: float) -> float:
    margin = float(margin)
    if not np.isfinite(margin) or margin < 0.0:
        raise ValueError(f"margin must be finite and >= 0, got {margin}")
    return margin


def _check_positive(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be finite and positive, got {value}")
    return value


def _singular_ratio(matrix: FloatArray, dimension: int) -> float:
    """sigma_min / sigma_max over ``dimension`` singular values; 0 if degenerate or unusable."""
    if matrix.size == 0 or min(matrix.shape) < dimension or not np.all(np.isfinite(matrix)):
        return 0.0
    try:
        singular = np.linalg.svd(matrix, compute_uv=False)
    except np.linalg.LinAlgError:
        return 0.0
    largest = singular[0]
    if not np.isfinite(largest) or largest <= 0.0:
        return 0.0
    ratio = float(singular[dimension - 1] / largest)
    return ratio if ratio > RANK_TOLERANCE else 0.0


def isotropy(positions: FloatArray, normals: FloatArray, center: FloatArray, scale: float) -> float:
    """Grasp isotropy index sigma_6(G) / sigma_1(G) in [0, 1]."""
    with np.errstate(all="ignore"):
        matrix = grasp_matrix(positions, normals, center=center, torque_scale=scale)
    return _singular_ratio(matrix, 6)


def uniformity(hand_jacobian: FloatArray | None, n_contacts: int) -> float:
    """Uniformity sigma_min(J) / sigma_max(J) of the hand Jacobian, in [0, 1].

    Parameters
    ----------
    hand_jacobian : ndarray, shape (3k, n_q) or None
        World-frame position Jacobian of each contact point with respect to the finger joints,
        three rows per contact in contact order. Rotating each contact's rows into its contact
        frame (``R_i^T J_i``) is an orthogonal change of basis and leaves the singular values
        unchanged, so the world frame is used as given. Joints whose column is (numerically)
        zero move no contact (fingers without contact, joints beyond the contact) and are
        dropped; the ratio is taken over the remaining ``min(3k, n_active)`` singular values.
        ``None`` (no kinematics available) gives 0.
    n_contacts : int
        Number of contacts ``k``.

    Raises
    ------
    ValueError
        If the Jacobian is not a finite (3k, n_q) array.
    """
    if hand_jacobian is None:
        return 0.0
    jacobian = np.asarray(hand_jacobian, dtype=float)
    if jacobian.ndim != 2 or jacobian.shape[0] != 3 * n_contacts:
        raise ValueError(
            f"hand_jacobian must have shape (3 * {n_contacts} contacts, n_joints) = "
            f"({3 * n_contacts}, n), got {jacobian.shape}"
        )
    if not np.all(np.isfinite(jacobian)):
        raise ValueError("hand_jacobian must be finite")
    if jacobian.size == 0:
        return 0.0
    with np.errstate(all="ignore"):
        norms = np.linalg.norm(jacobian, axis=0)
        largest = float(np.max(norms))
        if not np.isfinite(largest):
            return 0.0
        active = jacobian[:, norms > IDLE_JOINT_TOLERANCE * largest]
        if active.size == 0:
            return 0.0
        return _singular_ratio(active, min(active.shape))


def _default_scale(positions: FloatArray, center: FloatArray) -> float:
    """A torque scale from the contacts alone (any positive scale leaves force closure as is)."""
    with np.errstate(all="ignore"):
        radius = float(np.max(np.linalg.norm(positions - center, axis=1), initial=0.0))
    return radius if np.isfinite(radius) and radius > 0.0 else 1.0


def _wrench_space(
    positions: FloatArray,
    normals: FloatArray,
    *,
    mu: float,
    edges: int,
    center: FloatArray,
    scale: float,
    margin: float,
    patches: FloatArray | None = None,
) -> WrenchSpace:
    if len(positions) == 0:
        return WrenchSpace(0.0, 0.0, False, "no contacts")
    with np.errstate(all="ignore"):
        points = primitive_wrenches(
            positions, normals, mu=mu, edges=edges, center=center, torque_scale=scale,
            patches=patches,
        )
    return wrench_space(points, margin=margin)


def _resistance(positions: FloatArray, normals: FloatArray, *, mu: float, edges: int,
                center: FloatArray, scale: float, patches: FloatArray | None = None) -> float:
    with np.errstate(all="ignore"):
        points = primitive_wrenches(
            positions, normals, mu=mu, edges=edges, center=center, torque_scale=scale,
            patches=patches,
        )
    return transport_resistance(points)


def force_closure(
    contacts: Sequence[Contact],
    *,
    mu: float,
    edges: int = DEFAULT_CONE_EDGES,
    center: object,
    torque_scale: float | None = None,
    margin: float = DEFAULT_CLOSURE_MARGIN,
) -> bool:
    """Whether the contacts hold the object in force closure.

    True when the origin lies inside every facet of the L1 grasp wrench space by more than
    ``margin``. Degenerate contact sets (too few, coplanar wrenches, qhull failures) are not in
    force closure; this never raises for them.

    Parameters
    ----------
    contacts : sequence of Contact
        Contacts in the world frame.
    mu : float
        Coulomb friction coefficient, ``>= 0`` (:data:`DEFAULT_FRICTION` is 0.5).
    edges : int
        Friction-cone edges, ``>= 3`` (default 8, as GraspIt!).
    center : array_like, shape (3,)
        Object centre of mass, world frame, metres.
    torque_scale : float or None
        Torque divisor, metres. Scaling torques is an invertible linear map of wrench space and
        does not change force closure itself, only the units of ``margin``; ``None`` uses the
        largest contact distance from ``center``. Pass the object's maximum radius to get the
        same answer as :func:`grasp_metrics`.
    margin : float
        Required depth of the origin inside the GWS, scaled wrench units (default 1e-6).
    """
    center_array = _check_model(mu, edges, center)
    margin = _check_margin(margin)
    positions, normals = contact_arrays(contacts)
    scale = (
        _default_scale(positions, center_array)
        if torque_scale is None
        else _check_positive(torque_scale, "torque_scale")
    )
    space = _wrench_space(
        positions, normals, mu=mu, edges=edges, center=center_array, scale=scale, margin=margin,
        patches=patch_radii(contacts),
    )
    return space.force_closure


def grasp_metrics(
    contacts: Sequence[Contact],
    *,
    mu: float,
    edges: int = DEFAULT_CONE_EDGES,
    center: object,
    torque_scale: float,
    hand_jacobian: FloatArray | None = None,
    margin: float = DEFAULT_CLOSURE_MARGIN,
    references: MetricReferences = RAW_REFERENCES,
) -> GraspMetrics:
    """Force closure and the quality metrics of a grasp (the paper's four, ``sup`` and
    ``res``), raw and normalized.

    Parameters
    ----------
    contacts : sequence of Contact
        Contacts in the world frame.
    mu : float
        Coulomb friction coefficient, ``>= 0`` (:data:`DEFAULT_FRICTION` is 0.5).
    edges : int
        Friction-cone edges, ``>= 3`` (default 8, as GraspIt!).
    center : array_like, shape (3,)
        Object centre of mass, world frame, metres.
    torque_scale : float
        Torque divisor, the object's maximum radius (largest distance from ``center`` to its
        surface), metres.
    hand_jacobian : ndarray, shape (3k, n_q) or None
        World-frame position Jacobian of the contact points w.r.t. the finger joints, three rows
        per contact in the order of ``contacts``; ``None`` gives ``uni = 0``.
    margin : float
        Required depth of the origin inside the GWS for force closure (default 1e-6).
    references : MetricReferences
        The raw values that normalize to 1; default :data:`RAW_REFERENCES` (normalized =
        raw, clipped to [0, 1]).

    Returns
    -------
    GraspMetrics
        Every value finite, the normalized ones in [0, 1]; degenerate grasps score 0 with a
        reason.

    Raises
    ------
    ValueError
        For invalid parameters or a Jacobian of the wrong shape or with non-finite entries.
    """
    center_array = _check_model(mu, edges, center)
    scale = _check_positive(torque_scale, "torque_scale")
    margin = _check_margin(margin)
    positions, normals = contact_arrays(contacts)
    patches = patch_radii(contacts)
    uni = uniformity(hand_jacobian, len(positions))
    space = _wrench_space(
        positions, normals, mu=mu, edges=edges, center=center_array, scale=scale, margin=margin,
        patches=patches,
    )
    iso = isotropy(positions, normals, center_array, scale) if len(positions) else 0.0
    eps = float(space.epsilon) if space.force_closure else 0.0
    vol = float(space.volume) if space.volume > 0 else 0.0
    sup = float(space.support) if space.force_closure else 0.0
    res = _resistance(positions, normals, mu=mu, edges=edges, center=center_array,
                      scale=scale, patches=patches) if space.force_closure else 0.0
    return GraspMetrics(
        iso=references.normalize("iso", iso), eps=references.normalize("eps", eps),
        vol=references.normalize("vol", vol), uni=references.normalize("uni", uni),
        force_closure=space.force_closure, reason=space.reason,
        raw_iso=iso, raw_eps=eps, raw_vol=vol, raw_uni=uni,
        sup=references.normalize("sup", sup), raw_sup=sup,
        res=references.normalize("res", res), raw_res=res,
    )
