"""Ask/tell bookkeeping shared by every optimizer: data, validation, best point, seeding, state.

An optimizer's proposals are a function of its seed and the data told so far (see each class
for what, if anything, it keeps beyond that). Each proposal draws its randomness from a
generator derived from ``(seed, purpose, number of observations)``, so a run rebuilt from its
stored pairs draws the same numbers as the run that produced them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal, cast

import numpy as np
from numpy.typing import ArrayLike

from graspbo.arrays import BoolArray, FloatArray, IntArray
from graspbo.bo.design import sobol_points
from graspbo.bo.space import Space

Direction = Literal["maximize", "minimize"]
Phase = Literal["init", "bo"]

STATE_VERSION = 1

#: A predicate on candidate points: ``(n, d)`` points in the space's units -> ``(n,)`` booleans.
PointPredicate = Callable[[FloatArray], BoolArray]
#: A score of candidate points: ``(n, d)`` points in the space's units -> ``(n,)`` floats.
PointScore = Callable[[FloatArray], FloatArray]
#: How a feasible stream is ordered: as drawn; promising points (score <= 0) first, each part
#: in stream order; or by ascending score.
StreamOrder = Literal["stream", "promising", "score"]

#: Points of a feasible stream checked per call of the predicate.
CHECK_CHUNK = 16
#: How far a feasible stream is scanned for one point before giving up.
MAX_SCAN = 4096


class NoObservationsError(LookupError):
    """``best`` was requested before any observation was told."""


def _seed_entropy(seed: int | None) -> int:
    if seed is None:
        # drawn from the OS without a given entropy, it is one int (the stub allows any seed)
        return int(cast(int, np.random.SeedSequence().entropy))
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    return int(seed)


class AskTellOptimizer:
    """Base class: ``tell`` validated data, ``best``, seeding and ``state_dict``.

    Subclasses implement ``_propose(q, pending) -> (q, d)`` unit-cube points and ``_settings()``.

    Known constraints. ``feasible`` is a vectorized predicate on points (space units) that
    says which can be evaluated at all (for a grasp: reachable, no collision with the table):
    proposals are always feasible points, so no evaluation is spent on one the predicate
    rejects; it is not learned, it is asked. ``preference`` (optional, cheap) scores how far a
    point is from looking promising before any evaluation (for a grasp: how far the palm is
    beyond the fingers' reach of the surface): a score <= 0 is promising, lower is better.
    Subclasses use it where the data say nothing yet (see :class:`BayesianOptimizer`). The
    predicates' verdicts are cached per point; both must be deterministic.
    """

    def __init__(
        self, space: Space, *, seed: int | None = None, direction: Direction = "maximize",
        feasible: PointPredicate | None = None, preference: PointScore | None = None,
    ) -> None:
        if not isinstance(space, Space):
            raise TypeError(f"space must be a graspbo.bo.Space, got {type(space).__name__}")
        if direction not in ("maximize", "minimize"):
            raise ValueError(f"direction must be 'maximize' or 'minimize', got {direction!r}")
        self.space = space
        self.direction: Direction = direction
        self.seed = _seed_entropy(seed)
        self._sign = 1.0 if direction == "maximize" else -1.0
        self._x = np.empty((0, space.dim))
        self._u = np.empty((0, space.dim))
        self._y = np.empty(0)
        self.feasible = feasible
        self.preference = preference
        self._verdicts: dict[bytes, bool] = {}
        self._streams: dict[tuple[int, int], FloatArray] = {}
        self._orders: dict[tuple[int, int, StreamOrder], IntArray] = {}

    # -- data -------------------------------------------------------------------------------
    @property
    def n_observations(self) -> int:
        """Number of observations told so far."""
        return int(self._y.size)

    @property
    def observations(self) -> tuple[FloatArray, FloatArray]:
        """Copies of the told points ``(n, d)`` (space units) and values ``(n,)``."""
        return self._x.copy(), self._y.copy()

    def tell(self, x: ArrayLike, y: ArrayLike) -> None:
        """Record observations: one point ``x (d,)`` with scalar ``y``, or ``X (n, d)``, ``Y (n,)``.

        Raises
        ------
        ValueError
            If shapes disagree, a value is NaN or infinite, or a point lies outside the space.
        """
        x_arr = self.space.validate(x)
        y_arr = np.array(y, dtype=float)
        if x_arr.ndim == 1:
            if y_arr.size != 1 or y_arr.ndim > 1:
                raise ValueError(f"one point needs one scalar value, got y of shape {y_arr.shape}")
            x_arr, y_arr = x_arr[None, :], y_arr.reshape(1)
        elif y_arr.shape != (x_arr.shape[0],):
            raise ValueError(
                f"X of shape {x_arr.shape} needs Y of shape ({x_arr.shape[0]},), got "
                f"{y_arr.shape}"
            )
        if not np.all(np.isfinite(y_arr)):
            raise ValueError(
                "objective values must be finite (found NaN or inf); report a failed "
                "evaluation as a finite penalty value"
            )
        self._x = np.vstack([self._x, x_arr])
        self._u = np.vstack([self._u, np.clip(self.space.to_unit(x_arr), 0.0, 1.0)])
        self._y = np.concatenate([self._y, y_arr])

    @property
    def best(self) -> tuple[FloatArray, float]:
        """The best observation ``(x, y)`` in the optimization direction (first among ties).

        Raises
        ------
        NoObservationsError
            Before the first ``tell``.
        """
        if self.n_observations == 0:
            raise NoObservationsError("no observations yet: tell at least one before best")
        i = int(np.argmax(self._sign * self._y))
        return self._x[i].copy(), float(self._y[i])

    # -- proposals --------------------------------------------------------------------------
    @property
    def next_phase(self) -> Phase:
        """What produces the next proposal: the initial design (``"init"``) or the model."""
        return self.phase_after(0)

    def phase_after(self, n_pending: int) -> Phase:
        """What produces the proposal that follows ``n_pending`` pending points."""
        raise NotImplementedError

    def ask(self, batch: int | None = None, pending: ArrayLike | None = None) -> FloatArray:
        """Propose one point ``(d,)``, or ``batch`` points ``(batch, d)``, in the space's units.

        Asking again without telling returns the same proposal; for parallel evaluation ask
        for a batch. ``pending (p, d)`` are points handed out earlier and not told yet (other
        workers are evaluating them): the proposal is the one that would follow them in a batch
        ``p + batch`` long, so a model-based optimizer fantasizes them (see its batch strategy)
        and a sequence continues after them.
        """
        if batch is not None and (isinstance(batch, bool)
                                  or not isinstance(batch, (int, np.integer)) or batch < 1):
            raise ValueError(f"batch must be a positive integer, got {batch!r}")
        if pending is None:
            waiting = np.empty((0, self.space.dim))
        else:
            points = np.atleast_2d(np.asarray(pending, dtype=float))
            if points.ndim != 2 or points.shape[1] != self.space.dim:
                raise ValueError(f"pending must have shape (p, {self.space.dim}), "
                                 f"got {np.shape(pending)}")
            waiting = self.space.to_unit(points)
        proposed = self._propose(1 if batch is None else int(batch), waiting)
        return self.space.from_unit(proposed[0] if batch is None else proposed)

    def _propose(self, q: int, pending: FloatArray) -> FloatArray:
        """``q`` unit-cube points to follow the told ones and the ``pending`` unit-cube ones."""
        raise NotImplementedError

    # -- known constraints --------------------------------------------------------------------
    def feasible_mask(self, u: FloatArray) -> BoolArray:
        """Which unit-cube points ``(n, d)`` the feasibility predicate accepts (all without one).

        Verdicts are cached by exact coordinates, so a point is checked once.
        """
        mask = np.ones(len(u), dtype=bool)
        if self.feasible is None or len(u) == 0:
            return mask
        keys = [np.ascontiguousarray(row).tobytes() for row in u]
        todo = [i for i, key in enumerate(keys) if key not in self._verdicts]
        if todo:
            verdicts = np.asarray(self.feasible(self.space.from_unit(u[todo])), dtype=bool)
            if verdicts.shape != (len(todo),):
                raise ValueError(f"the feasibility predicate must return {len(todo)} booleans, "
                                 f"got shape {verdicts.shape}")
            for i, verdict in zip(todo, verdicts, strict=True):
                self._verdicts[keys[i]] = bool(verdict)
        for i, key in enumerate(keys):
            mask[i] = self._verdicts[key]
        return mask

    def known_infeasible(self) -> FloatArray:
        """Unit-cube points the feasibility predicate has rejected so far, ``(m, d)``."""
        rejected = [np.frombuffer(key, dtype=np.float64) for key, ok in self._verdicts.items()
                    if not ok]
        return np.array(rejected).reshape(-1, self.space.dim)

    def _stream(self, purpose: int, index: int, n: int) -> FloatArray:
        """The first ``n`` points of the scrambled Sobol stream ``(purpose, index)``."""
        key = (purpose, index)
        points = self._streams.get(key)
        if points is None or len(points) < n:
            size = max(n, 2 * (0 if points is None else len(points)), 64)
            points = sobol_points(self.space.dim, size, self._rng(purpose, index))
            self._streams[key] = points
        return points[:n]

    def _feasible_points(self, q: int, purpose: int, index: int, skip: int = 0,
                         order: StreamOrder = "stream") -> FloatArray:
        """The first ``q`` feasible points of a Sobol stream, in ``order``, after its first
        ``skip`` feasible ones (``order`` other than ``"stream"`` needs a preference score).

        Without a feasibility predicate and in stream order these are simply the stream's
        points. When the scan finds too few, the rest is filled with unchecked stream points
        (their evaluation then shows they are infeasible).
        """
        if self.preference is None:
            order = "stream"
        if self.feasible is None and order == "stream":
            return self._stream(purpose, index, skip + q)[skip:]
        stream = self._stream(purpose, index, MAX_SCAN)
        ranked = self._stream_order(stream, purpose, index, order)
        wanted = skip + q
        chosen: list[int] = []
        for start in range(0, len(ranked), CHECK_CHUNK):
            chunk = ranked[start:start + CHECK_CHUNK]
            chosen.extend(chunk[self.feasible_mask(stream[chunk])].tolist())
            if len(chosen) >= wanted:
                break
        picked = stream[chosen[skip:wanted]]
        if len(picked) < q:
            unused = np.setdiff1d(ranked, chosen, assume_unique=True)[: q - len(picked)]
            picked = np.vstack([picked, stream[unused]])
        return picked

    def _stream_order(self, stream: FloatArray, purpose: int, index: int,
                      order: StreamOrder) -> IntArray:
        """Indices of ``stream`` (the stream ``(purpose, index)``) in ``order``, cached."""
        key = (purpose, index, order)
        ranked = self._orders.get(key)
        if ranked is None:
            ranked = np.arange(len(stream))
            if order != "stream" and self.preference is not None:
                score = np.asarray(self.preference(self.space.from_unit(stream)), dtype=float)
                if score.shape != (len(stream),):
                    raise ValueError(f"the preference score must return {len(stream)} "
                                     f"values, got shape {score.shape}")
                if order == "promising":
                    promising = score <= 0.0
                    ranked = np.concatenate([ranked[promising], ranked[~promising]])
                else:
                    ranked = np.argsort(score, kind="stable")
            self._orders[key] = ranked
        return ranked

    def _rng(self, purpose: int, index: int) -> np.random.Generator:
        """Generator for one purpose (a small int) and index (usually the data count)."""
        return np.random.default_rng(
            np.random.SeedSequence(self.seed, spawn_key=(purpose, index))
        )

    # -- state ------------------------------------------------------------------------------
    def _settings(self) -> dict[str, Any]:
        return {}

    def _extra_state(self) -> dict[str, Any]:
        return {}

    def _load_extra_state(self, extra: dict[str, Any]) -> None:
        """Restore what :meth:`_extra_state` saved (nothing by default)."""

    def state_dict(self) -> dict[str, Any]:
        """A JSON-serializable snapshot: settings, seed, data and any cached learning state."""
        return {
            "type": type(self).__name__,
            "version": STATE_VERSION,
            "space": self.space.to_dict(),
            "seed": self.seed,
            "direction": self.direction,
            "settings": self._settings(),
            "x": self._x.tolist(),
            "y": self._y.tolist(),
            "extra": self._extra_state(),
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> AskTellOptimizer:
        """Rebuild an optimizer from :meth:`state_dict` output.

        Raises
        ------
        ValueError
            If the state belongs to another optimizer class or an unknown version.
        """
        if state.get("type") != cls.__name__:
            raise ValueError(f"state is of a {state.get('type')!r}, not a {cls.__name__}")
        if state.get("version") != STATE_VERSION:
            raise ValueError(f"unsupported state version {state.get('version')!r}")
        opt = cls._from_settings(
            Space.from_dict(state["space"]), state["seed"], state["direction"],
            state["settings"],
        )
        if state["y"]:
            opt.tell(np.array(state["x"], dtype=float), np.array(state["y"], dtype=float))
        opt._load_extra_state(state["extra"])
        return opt

    @classmethod
    def _from_settings(
        cls, space: Space, seed: int, direction: Direction, settings: dict[str, Any]
    ) -> AskTellOptimizer:
        return cls(space, seed=seed, direction=direction, **settings)
