"""Maximization of an acquisition over the unit cube.

Global stage: a scrambled Sobol set of candidates, evaluated in one batch through the
acquisition's ``screened`` (the unscented EI only at the candidates its screen keeps, see
:meth:`UnscentedExpectedImprovement.screened`).
Local stage: a box-constrained Newton method (Hessians by finite differences of the analytic
gradient), one run per start with their evaluations batched (see
:mod:`graspbo.bo.box_newton`), from the best few candidates and from a few points around the
incumbent (tiny Gaussian perturbations, so optima next to the best observation are polished to
high precision). Points already evaluated are never returned.

Periodic coordinates (circles, 0 and 1 the same point): the polish runs across the interval's
ends there (the acquisition being periodic in them) and its end points are wrapped back into
``[0, 1)``; distances to evaluated and rejected points go the short way round.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graspbo.arrays import BoolArray, FloatArray
from graspbo.bo.acquisition import Acquisition
from graspbo.bo.box_newton import minimize_batch
from graspbo.bo.constants import DUPLICATE_TOLERANCE
from graspbo.bo.design import sobol_points
from graspbo.bo.timing import PhaseTimer

#: Random draws tried for a fresh point when every candidate is too close to the data.
_RANDOM_TRIES = 1000


@dataclass(frozen=True)
class AcquisitionSearch:
    """Settings of the acquisition maximizer (defaults stated).

    Parameters
    ----------
    n_candidates
        Sobol candidates of the global stage (default 1024).
    n_polish
        Best distinct candidates polished by the local stage (default 5).
    n_local
        Local-stage starts around the incumbent (default 3).
    local_scale
        Standard deviation of those starts' perturbation on the unit cube (default 1e-3).
    max_iter
        Newton iteration limit per start (default 100).
    max_checks
        With a feasibility predicate, how many of the best fresh points are checked, in order
        of acquisition, before giving up (default 64).
    check_radius
        Candidates closer than this (max-norm, unit cube) to a point already found infeasible,
        or to a candidate checked before them in the same search, are passed over unchecked
        (default 0.02: a few millimetres and degrees of a grasp pose).
    """

    n_candidates: int = 1024
    n_polish: int = 5
    n_local: int = 3
    local_scale: float = 1e-3
    max_iter: int = 100
    max_checks: int = 64
    check_radius: float = 0.02

    def __post_init__(self) -> None:
        if self.n_candidates < 1 or self.n_polish < 0 or self.n_local < 0 or self.max_iter < 1:
            raise ValueError(
                "need n_candidates >= 1, n_polish >= 0, n_local >= 0, max_iter >= 1; got "
                f"{self.n_candidates}, {self.n_polish}, {self.n_local}, {self.max_iter}"
            )
        if self.max_checks < 1 or not self.check_radius >= 0:
            raise ValueError(f"need max_checks >= 1 and check_radius >= 0; got "
                             f"{self.max_checks}, {self.check_radius}")
        if not self.local_scale > 0:
            raise ValueError(f"local_scale must be positive, got {self.local_scale}")


def max_norm_gaps(u: FloatArray, points: FloatArray,
                  periodic: BoolArray | None = None) -> FloatArray:
    """Max-norm distances ``(q, n)`` between the rows of ``u (q, d)`` and ``points (n, d)``,
    the short way round in the ``periodic (d,)`` coordinates."""
    gap = np.abs(u[:, None, :] - points[None, :, :])
    if periodic is not None:
        gap = np.where(periodic, np.minimum(gap, 1.0 - gap), gap)
    gaps: FloatArray = gap.max(axis=2)
    return gaps


def is_duplicate(u: FloatArray, observed: FloatArray,
                 tolerance: float = DUPLICATE_TOLERANCE,
                 periodic: BoolArray | None = None) -> BoolArray:
    """For each row of ``u (q, d)``, whether it lies within ``tolerance`` (max-norm) of a row
    of ``observed (n, d)``; by default, whether it coincides with one."""
    if observed.shape[0] == 0:
        return np.zeros(u.shape[0], dtype=bool)
    duplicate: BoolArray = np.any(max_norm_gaps(u, observed, periodic) <= tolerance, axis=1)
    return duplicate


def into_cube(u: FloatArray, periodic: BoolArray | None) -> FloatArray:
    """``u (..., d)`` in the unit cube: clipped to ``[0, 1]``, and in the ``periodic (d,)``
    coordinates taken modulo 1, into ``[0, 1)``."""
    clipped: FloatArray = np.clip(u, 0.0, 1.0)
    if periodic is None:
        return clipped
    inside: FloatArray = np.where(periodic, np.mod(u, 1.0), clipped)
    return inside


def polish(acquisition: Acquisition, starts: FloatArray, max_iter: int,
           periodic: BoolArray | None = None) -> FloatArray:
    """Run the box-constrained Newton method from every row of ``starts (k, d)`` within the
    unit cube (across the ends of the ``periodic (d,)`` coordinates, wrapped back after).

    Each start is its own problem (see :mod:`graspbo.bo.box_newton`), and one vectorized
    acquisition evaluation serves all the unfinished starts at each step. Returns ``(k, d)``.
    """
    def negative(points: FloatArray) -> tuple[FloatArray, FloatArray]:
        value, grad = acquisition.value_and_grad(points)
        return -value, -grad

    dim = starts.shape[1]
    lower, upper = np.zeros(dim), np.ones(dim)
    if periodic is not None:  # a full turn either way: no bound is ever met
        lower, upper = np.where(periodic, -1.0, lower), np.where(periodic, 2.0, upper)
    return into_cube(minimize_batch(negative, starts, lower, upper, max_iter=max_iter).x,
                     periodic)


def _first_feasible(ranked: FloatArray, observed: FloatArray,
                    feasible: Callable[[FloatArray], BoolArray], infeasible: FloatArray | None,
                    search: AcquisitionSearch, tolerance: float,
                    periodic: BoolArray | None) -> FloatArray | None:
    """The first of ``ranked (k, d)`` farther than ``tolerance`` from ``observed`` that
    ``feasible`` accepts, checking at most ``search.max_checks`` points, none near a known
    infeasible point or an earlier one (rows are tested in order, so the search usually stops
    after a few)."""
    avoid = np.empty((0, ranked.shape[1])) if infeasible is None else infeasible
    checked = 0
    for row in range(len(ranked)):
        point: FloatArray = ranked[row]
        if checked >= search.max_checks:
            break
        if is_duplicate(point[None, :], observed, tolerance, periodic)[0]:
            continue
        near = max_norm_gaps(point[None, :], avoid, periodic)
        if near.size and near.min() < search.check_radius:
            continue
        checked += 1
        if feasible(point[None, :])[0]:
            return point
        avoid = np.vstack([avoid, point])
    return None


def maximize_acquisition(
    acquisition: Acquisition,
    observed: FloatArray,
    incumbent: FloatArray,
    rng: np.random.Generator,
    search: AcquisitionSearch,
    feasible: Callable[[FloatArray], BoolArray] | None = None,
    infeasible: FloatArray | None = None,
    spacing: float = 0.0,
    timer: PhaseTimer | None = None,
    periodic: BoolArray | None = None,
) -> FloatArray | None:
    """Return the unit-cube point ``(d,)`` of highest acquisition not in ``observed``.

    ``observed (n, d)`` are the evaluated (and pending) points; ``incumbent (d,)`` the best one.
    With ``spacing > 0`` the point also keeps more than that max-norm distance from every
    observed point.
    With ``feasible`` (a predicate on unit-cube points), the best point it accepts among the
    ``search.max_checks`` best fresh ones, or ``None`` when it accepts none of them; points
    near ``infeasible (m, d)`` (points it rejected before) or near an earlier candidate are
    not checked. A ``timer`` gets the time of the ``"global"`` and ``"local"`` stages and of
    the ``"feasibility"`` checks. ``periodic (d,)`` marks the coordinates that are circles.
    """
    timer = timer if timer is not None else PhaseTimer()
    dim = incumbent.size
    with timer.phase("global"):
        candidates = sobol_points(dim, search.n_candidates, rng)
        values = acquisition.screened(candidates)
        order = np.argsort(-values, kind="stable")
    local = incumbent + search.local_scale * rng.standard_normal((search.n_local, dim))
    starts = np.vstack([candidates[order[: search.n_polish]], into_cube(local, periodic)])
    pool, pool_values = candidates, values
    if len(starts):
        with timer.phase("local"):
            polished = polish(acquisition, starts, search.max_iter, periodic)
            polished_values = acquisition(polished)
        keep = np.isfinite(polished_values)
        pool = np.vstack([polished[keep], candidates])
        pool_values = np.concatenate([polished_values[keep], values])
    ranked = np.argsort(-pool_values, kind="stable")
    tolerance = max(spacing, DUPLICATE_TOLERANCE)
    if feasible is not None:
        with timer.phase("feasibility"):
            return _first_feasible(pool[ranked], observed, feasible, infeasible, search,
                                   tolerance, periodic)
    for chunk in (ranked[:16], ranked[16:]):  # the best points first; rarely more is needed
        fresh = chunk[~is_duplicate(pool[chunk], observed, tolerance, periodic)]
        if fresh.size:
            best: FloatArray = pool[fresh[0]]
            return best
    # every candidate is too close to an evaluated point: take a random fresh one
    for _ in range(_RANDOM_TRIES):
        u = rng.random(dim)
        if not is_duplicate(u[None, :], observed, tolerance, periodic)[0]:
            return u
    return u  # the spacing leaves no room in the box: a point near the data, still a new one
