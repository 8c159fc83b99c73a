"""A unit-cube optimizer gated by rejection: a cheap feasibility check before any evaluation.

The wrapped optimizer asks a point; when the check rejects it, the optimizer is told
:data:`REJECTED_Y` for it (the paper's value of an infeasible pose, so it learns the region is
bad) and asked again, without an evaluation. :meth:`RejectionGate.ask` returns the first
accepted point, or ``None`` once the run has had ``max_rejections`` rejections (it gave up).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

import numpy as np

from peers.base import UnitCubeOptimizer

#: The value told for a rejected point: y of an infeasible pose.
REJECTED_Y = 0.0
#: Rejections a run may have in all before it gives up.
MAX_REJECTIONS = 2000

T = TypeVar("T")


class RejectionGate:
    """An ask/tell optimizer whose asks are screened by a feasibility check.

    Parameters
    ----------
    optimizer : UnitCubeOptimizer
        The optimizer to gate.
    feasible : callable
        ``feasible(u) -> bool`` for one unit-cube point ``(d,)``; it is not timed here.
    max_rejections : int
        Rejections of the whole run after which :meth:`ask` gives up.

    Attributes
    ----------
    optimizer_seconds : float
        Time spent in the wrapped optimizer's asks and tells, rejected points' tells included.
    rejected : int
        Points the check has rejected so far.
    """

    def __init__(self, optimizer: UnitCubeOptimizer, feasible: Callable[[np.ndarray], bool], *,
                 max_rejections: int = MAX_REJECTIONS) -> None:
        self.optimizer = optimizer
        self.feasible = feasible
        self.max_rejections = max_rejections
        self.optimizer_seconds = 0.0
        self.rejected = 0

    def _timed(self, call: Callable[..., T], *args: object) -> T:
        start = time.perf_counter()
        result = call(*args)
        self.optimizer_seconds += time.perf_counter() - start
        return result

    def ask(self) -> np.ndarray | None:
        """The optimizer's next accepted point, or ``None`` when the rejections ran out."""
        while self.rejected < self.max_rejections:
            u = self._timed(self.optimizer.ask)
            if self.feasible(u):
                return u
            self._timed(self.optimizer.tell, u, REJECTED_Y)
            self.rejected += 1
        return None

    def tell(self, u: np.ndarray, y: float) -> None:
        """Report the evaluated value of the accepted point ``u``."""
        self._timed(self.optimizer.tell, u, y)
