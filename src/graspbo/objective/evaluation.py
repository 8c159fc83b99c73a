"""The paper's grasp evaluation functions, composed from a :class:`GraspOutcome`.

Components (every one is kept in the :class:`Evaluation`):

- ``Q_c``: 1 when the outcome is feasible (reachable, IK found, no workbench or self collision)
  and its physics run did not fail, else 0.
- ``Q_f``: 1 when the contacts the metrics see (``outcome.contacts``) are in force closure.
- ``iso, eps, vol, uni``: the metrics of those contacts normalized by the function's fixed
  references (:mod:`graspbo.grasp.normalization`); ``raw_iso`` ... ``raw_uni`` before it;
  ``sup`` and ``raw_sup`` the gravity support, ``res`` and ``raw_res`` the transport
  resistance (neither the paper's; :mod:`graspbo.grasp.metrics`).
- ``Q_m = w1 iso + w2 eps + w3 vol + w4 uni (+ w5 sup + w6 res)`` for a force-closure grasp and 0
  otherwise: the paper computes the grasp quality only "when an iteration results in a grasp
  with force closure" and takes it as 0 otherwise (Sec. III-C).
- ``AR = exp(-lambda n_j)`` for ``n_j > 0`` hand links colliding with the object, else 0;
  ``CR = 1 - exp(-lambda n_c)`` for ``n_c`` fingertip contact points. The paper defines n_c as
  "the number of contact points at the hand's fingertips" without saying what a contact point
  of a tactile fingertip is: ``count="taxels"`` (default) counts the active taxels, as a
  tactile fingertip reports one contact point per taxel in contact (15-25 for a firm
  three-finger grasp, so CR spans the range of AR); ``count="contacts"`` counts one per
  fingertip in contact (at most 3 here, CR <= 0.26); ``CP`` the collision penalty of
  Castanheira et al. (2018) for ``n_j > 0``, else 0 (:mod:`graspbo.grasp.heuristics`).

Evaluation functions (``alpha`` and ``lambda`` = ``decay`` are 0.1 in the paper):

- ``"simple"`` (Eq. 7):  ``y = Q_c Q_f Q_m``
- ``"cp"`` (Castanheira's collision penalty): ``y = Q_c Q_f Q_m`` without collision and
  ``y = Q_c CP`` when the hand collides with the object (``n_j > 0``): a colliding grasp is not
  scored by its metric; an infeasible pose scores 0 as in every function.
- ``"ar"`` (Eq. 8):  ``y = Q_c Q_f (Q_m + alpha AR)``
- ``"gr"`` (Eq. 6):  ``y = Q_c (Q_m + alpha (AR + CR))``

``y_simple`` is computed for every function: the paper compares all of them on it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from graspbo.choices import CONTACT_COUNTS, ContactCount
from graspbo.grasp import (
    DEFAULT_CONE_EDGES,
    DEFAULT_FRICTION,
    RAW_REFERENCES,
    MetricReferences,
    QualityWeights,
    approximation_reward,
    collision_penalty,
    contact_reward,
    grasp_metrics,
)
from graspbo.grasp.heuristics import DEFAULT_DECAY
from graspbo.outcome import GraspOutcome

EvaluationKind = Literal["simple", "cp", "ar", "gr"]
EVALUATION_KINDS: tuple[EvaluationKind, ...] = ("simple", "cp", "ar", "gr")

#: Weight alpha of the heuristic terms AR and CR (the paper's value).
DEFAULT_ALPHA = 0.1
#: The paper's line between below- and above-average grasps (Table III).
GOOD_GRASP = 0.5


@dataclass(frozen=True)
class Evaluation:
    """The score of one grasp outcome and every component it was composed from.

    Attributes
    ----------
    kind : {"simple", "cp", "ar", "gr"}
        The evaluation function that produced ``y``.
    y : float
        The objective value.
    y_simple : float
        ``Q_c Q_f Q_m``, the common metric of all functions.
    Q_c, Q_f : float
        Feasibility and force closure, each 0 or 1.
    iso, eps, vol, uni : float
        The normalized quality metrics of the scored contacts, in [0, 1].
    raw_iso, raw_eps, raw_vol, raw_uni : float
        The same metrics before normalization.
    sup, raw_sup : float
        The gravity support, normalized and raw.
    res, raw_res : float
        The transport resistance, normalized and raw.
    Q_m : float
        Weighted quality of a force-closure grasp, 0 without force closure.
    AR, CR, CP : float
        Approximation reward, contact reward, collision penalty.
    n_j, n_c : int
        Hand links colliding with the object; fingertip contacts scored.
    reason : str or None
        Why ``Q_c`` or ``Q_f`` is 0 (infeasibility, physics failure, or no force closure).
    """

    kind: EvaluationKind
    y: float
    y_simple: float
    Q_c: float
    Q_f: float
    iso: float
    eps: float
    vol: float
    uni: float
    Q_m: float
    AR: float
    CR: float
    CP: float
    n_j: int
    n_c: int
    reason: str | None = None
    raw_iso: float = 0.0
    raw_eps: float = 0.0
    raw_vol: float = 0.0
    raw_uni: float = 0.0
    sup: float = 0.0
    raw_sup: float = 0.0
    res: float = 0.0
    raw_res: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """Every field in a JSON-ready dictionary."""
        return asdict(self)


def records_force_closure(components: Mapping[str, Any]) -> bool:
    """Whether the components of an evaluation (:meth:`Evaluation.as_dict`, as stored with a
    trial) record force closure (``Q_f = 1``)."""
    return components.get("Q_f") == 1.0


@dataclass(frozen=True)
class EvaluationFunction:
    """One of the paper's evaluation functions with its constants; call it on an outcome.

    Parameters
    ----------
    kind : {"simple", "cp", "ar", "gr"}
        Which function (module docstring).
    weights : QualityWeights
        Weights of Q_m, default all on ``eps`` (the paper's w2 = 1).
    alpha : float
        Weight of the heuristic terms, ``>= 0``, default :data:`DEFAULT_ALPHA`.
    decay : float
        Decay rate lambda of AR and CR, ``> 0``, default 0.1 (the paper's value).
    mu : float
        Friction coefficient of the contact model, ``>= 0``, default
        :data:`graspbo.grasp.DEFAULT_FRICTION`.
    edges : int
        Edges of the linearized friction cone, default 8.
    references : MetricReferences
        The raw metric values that normalize to 1 (the object's and hand's; see
        :mod:`graspbo.grasp.normalization`); default :data:`graspbo.grasp.RAW_REFERENCES`.
    count : {"taxels", "contacts"}
        What ``n_c`` counts (module docstring), default ``"taxels"``.

    Raises
    ------
    ValueError
        For an unknown kind or a constant out of range.
    """

    kind: EvaluationKind
    weights: QualityWeights = field(default_factory=QualityWeights)
    alpha: float = DEFAULT_ALPHA
    decay: float = DEFAULT_DECAY
    mu: float = DEFAULT_FRICTION
    edges: int = DEFAULT_CONE_EDGES
    references: MetricReferences = RAW_REFERENCES
    count: ContactCount = "taxels"

    def __post_init__(self) -> None:
        if self.kind not in EVALUATION_KINDS:
            raise ValueError(
                f"unknown evaluation function {self.kind!r}; expected one of {EVALUATION_KINDS}"
            )
        if not isinstance(self.weights, QualityWeights):
            raise ValueError(
                f"weights must be QualityWeights, got {type(self.weights).__name__} "
                "(build them with QualityWeights.parse or QualityWeights.single)"
            )
        if not (math.isfinite(self.alpha) and self.alpha >= 0.0):
            raise ValueError(f"alpha must be finite and >= 0, got {self.alpha}")
        if not (math.isfinite(self.decay) and self.decay > 0.0):
            raise ValueError(f"decay must be finite and positive, got {self.decay}")
        if not (math.isfinite(self.mu) and self.mu >= 0.0):
            raise ValueError(f"friction coefficient mu must be finite and >= 0, got {self.mu}")
        if isinstance(self.edges, bool) or not isinstance(self.edges, int) or self.edges < 3:
            raise ValueError(f"friction cone edges must be an integer >= 3, got {self.edges!r}")
        if self.count not in CONTACT_COUNTS:
            raise ValueError(f"n_c counts one of {CONTACT_COUNTS}, got {self.count!r}")

    def __call__(self, outcome: GraspOutcome) -> Evaluation:
        """Score ``outcome``."""
        q_c = 1.0 if outcome.feasible and outcome.failure is None else 0.0
        metrics = grasp_metrics(
            outcome.contacts,
            mu=self.mu,
            edges=self.edges,
            center=outcome.object_center,
            torque_scale=outcome.torque_scale,
            hand_jacobian=outcome.hand_jacobian,
            references=self.references,
        )
        q_f = 1.0 if metrics.force_closure else 0.0
        q_m = q_f * self.weights.combine(metrics)
        n_j = outcome.n_colliding_links
        n_c = outcome.n_fingertip_contacts if self.count == "taxels" else len(outcome.contacts)
        ar = approximation_reward(n_j, self.decay)
        cr = contact_reward(n_c, self.decay)
        cp = collision_penalty(n_j)
        y_simple = q_c * q_f * q_m
        if self.kind == "simple":
            y = y_simple
        elif self.kind == "cp":
            y = q_c * (cp if n_j > 0 else q_f * q_m)
        elif self.kind == "ar":
            y = q_c * q_f * (q_m + self.alpha * ar)
        else:
            y = q_c * (q_m + self.alpha * (ar + cr))
        return Evaluation(
            kind=self.kind,
            y=float(y),
            y_simple=float(y_simple),
            Q_c=q_c,
            Q_f=q_f,
            iso=float(metrics.iso),
            eps=float(metrics.eps),
            vol=float(metrics.vol),
            uni=float(metrics.uni),
            Q_m=float(q_m),
            AR=ar,
            CR=cr,
            CP=cp,
            n_j=n_j,
            n_c=n_c,
            reason=outcome.infeasible_reason or outcome.failure or metrics.reason,
            raw_iso=float(metrics.raw_iso),
            raw_eps=float(metrics.raw_eps),
            raw_vol=float(metrics.raw_vol),
            raw_uni=float(metrics.raw_uni),
            sup=float(metrics.sup),
            raw_sup=float(metrics.raw_sup),
            res=float(metrics.res),
            raw_res=float(metrics.raw_res),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description, e.g. for a run's config."""
        return {
            "kind": self.kind,
            "weights": list(self.weights.as_tuple()),
            "alpha": self.alpha,
            "decay": self.decay,
            "mu": self.mu,
            "edges": self.edges,
            "references": self.references.as_dict(),
            "count": self.count,
        }


def make_evaluation(
    kind: EvaluationKind,
    weights: QualityWeights | None = None,
    *,
    alpha: float = DEFAULT_ALPHA,
    decay: float = DEFAULT_DECAY,
    mu: float = DEFAULT_FRICTION,
    edges: int = DEFAULT_CONE_EDGES,
    references: MetricReferences = RAW_REFERENCES,
    count: ContactCount = "taxels",
) -> EvaluationFunction:
    """The evaluation function ``kind``; ``weights`` default to ``QualityWeights()`` (w2 = 1)."""
    return EvaluationFunction(
        kind=kind,
        weights=QualityWeights() if weights is None else weights,
        alpha=float(alpha),
        decay=float(decay),
        mu=float(mu),
        edges=edges,
        references=references,
        count=count,
    )
