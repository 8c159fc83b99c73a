"""Weights of the quality metric Q_m = w1 Q_iso + w2 Q_eps + w3 Q_v + w4 Q_uni (+ w5 Q_sup
+ w6 Q_res).

The paper's Q_m weights its four metrics. A fifth weight, on the gravity support ``sup``, and a
sixth, on the transport resistance ``res`` (:mod:`graspbo.grasp.metrics`; neither the paper's),
are 0 unless five or six weights are given; :data:`LIFT_WEIGHTS`, the weights ``graspbo
fit-weights`` learned from lift outcomes that graspbo's searches use by default, has five.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

from graspbo.choices import METRIC_NAMES, QUALITY_TERMS, QualityTerm
from graspbo.grasp.metrics import GraspMetrics

#: Allowed deviation of the weight sum from 1 (round-off of user-written decimals).
WEIGHT_SUM_TOLERANCE = 1e-9
#: The lengths a weight sequence may have: the paper's four, with ``sup``, with ``res``.
WEIGHT_COUNTS = (len(METRIC_NAMES), len(METRIC_NAMES) + 1, len(QUALITY_TERMS))


@dataclass(frozen=True)
class QualityWeights:
    """Non-negative weights of the metrics, summing to 1 (the paper's Eq. for Q_m).

    Parameters
    ----------
    iso, eps, vol, uni : float
        Weights w1..w4 of Q_iso, Q_eps, Q_v and Q_uni. The default, ``eps=1``, is the paper's
        main setting (w2 = 1).
    sup : float
        Weight w5 of the gravity support Q_sup (not the paper's; default 0).
    res : float
        Weight w6 of the transport resistance Q_res (not the paper's; default 0).

    Raises
    ------
    ValueError
        If a weight is negative or not finite, or the weights do not sum to 1 within 1e-9.
    """

    iso: float = 0.0
    eps: float = 1.0
    vol: float = 0.0
    uni: float = 0.0
    sup: float = 0.0
    res: float = 0.0

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"weight {item.name} must be a number, got {value!r}")
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"weight {item.name} must be finite and >= 0, got {value}")
            object.__setattr__(self, item.name, float(value))
        total = self.iso + self.eps + self.vol + self.uni + self.sup + self.res
        if abs(total - 1.0) > WEIGHT_SUM_TOLERANCE:
            terms = " + ".join(QUALITY_TERMS[:len(self.as_tuple())])
            raise ValueError(f"weights must sum to 1, got {terms} = {total!r}")

    @classmethod
    def single(cls, name: QualityTerm) -> QualityWeights:
        """All weight on one metric: ``"iso"``, ``"eps"``, ``"vol"``, ``"uni"``, ``"sup"`` or
        ``"res"``."""
        if name not in QUALITY_TERMS:
            raise ValueError(f"unknown metric {name!r}; expected one of {QUALITY_TERMS}")
        values = dict.fromkeys(QUALITY_TERMS, 0.0)
        values[name] = 1.0
        return cls(**values)

    @classmethod
    def of(cls, values: Sequence[float]) -> QualityWeights:
        """Weights from a sequence of four (iso, eps, vol, uni), five (and sup) or six (and
        res) numbers, as run and study settings store them.

        Raises
        ------
        ValueError
            For another count, or weights :class:`QualityWeights` refuses.
        """
        if len(values) not in WEIGHT_COUNTS:
            raise ValueError(f"weights must have 4 entries (iso, eps, vol, uni), 5 (and sup) "
                             f"or 6 (and res), got {tuple(values)}")
        return cls(*values)

    @classmethod
    def parse(cls, text: str) -> QualityWeights:
        """Weights from ``"w1,w2,w3,w4"`` (iso, eps, vol, uni), e.g. ``"0,1,0,0"``,
        ``"w1,w2,w3,w4,w5"`` with the gravity support's weight, or ``"w1,...,w6"`` with the
        transport resistance's."""
        parts = [part.strip() for part in str(text).split(",")]
        if len(parts) not in WEIGHT_COUNTS:
            raise ValueError(
                f"weights must be four comma-separated numbers w1,w2,w3,w4 (iso, eps, vol, "
                f"uni), five with w5 (sup) or six with w6 (res), got {text!r}"
            )
        try:
            values = [float(part) for part in parts]
        except ValueError:
            raise ValueError(f"weights must be numbers, got {text!r}") from None
        return cls.of(values)

    def combine(self, metrics: GraspMetrics) -> float:
        """Q_m, the weighted sum of the metrics, in [0, 1].

        A plain weighted sum: gating by force closure (Q_f) is left to the evaluation function.
        """
        return (
            self.iso * metrics.iso
            + self.eps * metrics.eps
            + self.vol * metrics.vol
            + self.uni * metrics.uni
            + self.sup * metrics.sup
            + self.res * metrics.res
        )

    def as_tuple(self) -> tuple[float, ...]:
        """``(w1, w2, w3, w4)``, ``w5`` after them when it or ``w6`` is not 0, and ``w6``
        when it is not 0 (a weight format stays the one it was written in)."""
        paper = (self.iso, self.eps, self.vol, self.uni)
        if self.res:
            return (*paper, self.sup, self.res)
        return (*paper, self.sup) if self.sup else paper


#: Q_m weights learned from lifts: ``graspbo fit-weights`` on 2,428 perturbed lifts of the 607
#: distinct force-closure grasps of 30 default runs (chips can, mug, mustard bottle, Duplo,
#: upright drill; seeds 300-305), docs/lift_weights.md. Held out, they predict lifts better
#: than each of the paper's single metrics (log-loss), and runs that maximize them return
#: grasps that lift more often than with the paper's w2 = 1 (docs/bench_robust.md). The default
#: of graspbo's own searches; the paper's strategy keeps w2 = 1.
LIFT_WEIGHTS = QualityWeights(iso=0.0017, eps=0.0071, vol=0.0017, uni=0.5553, sup=0.4342)
