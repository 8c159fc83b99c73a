"""The Bayesian optimizer: initial design, then GP + hyperparameter learning + acquisition."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from graspbo.arrays import BoolArray, FloatArray
from graspbo.bo.acq_optimizer import maximize_acquisition
from graspbo.bo.acquisition import (
    Acquisition,
    LogExpectedImprovement,
    UnscentedExpectedImprovement,
    UpperConfidenceBound,
)
from graspbo.bo.base import AskTellOptimizer, Direction, Phase, PointPredicate, PointScore
from graspbo.bo.constants import CONSTANT_Y_STD
from graspbo.bo.design import initial_design, sobol_points
from graspbo.bo.gp import GaussianProcess
from graspbo.bo.likelihood import MarginalLikelihood
from graspbo.bo.settings import BOSettings
from graspbo.bo.space import Space
from graspbo.bo.timing import PhaseTimer
from graspbo.bo.unscented import UnscentedTransform

_DESIGN, _LEARN, _ACQ = 10, 11, 12


class BayesianOptimizer(AskTellOptimizer):
    """GP Bayesian optimization with MCMC-sampled hyperparameters and sample-averaged EI.

    The first ``n_init`` asks return the seeded initial design; later asks standardize the
    observed values, learn the GP hyperparameters on the unit cube, and maximize the
    acquisition. All settings are keyword arguments of :class:`BOSettings`.

    Parameters
    ----------
    space
        The search space.
    seed
        Seed (default None: fresh entropy, recorded in ``seed`` and the state).
    direction
        ``"maximize"`` (default) or ``"minimize"``.
    **settings
        Fields of :class:`BOSettings` (``n_init=20``, ``hyperparameters="mcmc"``, ...).

    Notes
    -----
    Reproducibility. Every random draw of an ask comes from a generator derived from the seed
    and the number of observations, and with ``relearn_every=k`` hyperparameters are always
    learned from the data prefix at the last scheduled relearn. Hence an optimizer rebuilt from
    stored ``(x, y)`` pairs (same arguments, then ``tell``) proposes exactly what the
    uninterrupted run proposed with ``"map"`` and ``"ml2"``. With ``"mcmc"`` the chains continue
    from their previous samples; a rebuild from pairs alone has lost them and restarts the
    chains from the MAP estimate, so its proposals are statistically equivalent but not equal.
    :meth:`state_dict` stores the chains, and :meth:`from_state` reproduces the run exactly;
    so does a rebuild that asks before telling each stored point, as the uninterrupted run did
    (what :func:`graspbo.optimize.loop.replay` does on resume).
    The told points need not be the design points: with ``n`` observations and ``n < n_init``
    the next ask returns the design's point ``n``.

    Flat data. While every told value is the same (a grasp search where nothing has touched
    the object yet), a GP has nothing to model and EI would only seek the corners of the box;
    the asks then continue with a second scrambled Sobol stream.

    Known constraints. With a ``feasible`` predicate the initial design is made of the first
    feasible points of the design's Sobol stream, the flat-data continuation skips infeasible
    points, and the acquisition's ranked maximizers are checked in order, the first feasible
    one being proposed (a feasible stream point when none of the
    :attr:`AcquisitionSearch.max_checks` best is). Candidates next to points it rejected
    before are passed over, so a run rebuilt from stored pairs alone (which has not seen those
    rejections) may propose differently from the uninterrupted run.

    Prior. With a ``preference`` score the design takes the promising feasible points (score
    <= 0) first, in stream order, so it still fills the promising region; and the flat-data
    continuation takes the feasible points of its stream in ascending score: when the design
    found nothing (for a grasp: no pose touched the object), the next trials go where the
    prior is surest (the palms nearest to the surface) instead of anywhere.
    """

    def __init__(
        self,
        space: Space,
        *,
        seed: int | None = None,
        direction: Direction = "maximize",
        feasible: PointPredicate | None = None,
        preference: PointScore | None = None,
        **settings: Any,
    ) -> None:
        super().__init__(space, seed=seed, direction=direction, feasible=feasible,
                         preference=preference)
        self.settings = BOSettings(**settings)
        noise = self.settings.input_noise
        if noise is not None and len(noise) != space.dim:
            raise ValueError(f"input_noise has {len(noise)} values for a {space.dim}-dimensional "
                             "space")
        if any(i >= space.dim for i in self.settings.periodic):
            raise ValueError(f"periodic names dimension {max(self.settings.periodic)} of a "
                             f"{space.dim}-dimensional space")
        self._periodic: BoolArray | None = None
        if self.settings.periodic:
            self._periodic = np.isin(np.arange(space.dim), self.settings.periodic)
        self._unscented = None if noise is None else UnscentedTransform(
            noise, self.settings.unscented_kappa, self._periodic)
        self._learner = self.settings.learner()
        self._timer = PhaseTimer()
        self._design: FloatArray | None = None
        self._learned: tuple[int, FloatArray] | None = None
        self._spacing = 0.0

    @property
    def spacing(self) -> float:
        """Max-norm distance on the unit cube that the model's proposals keep from every
        evaluated and pending point (default 0: only exact duplicates are avoided).

        A run-time knob, not a setting: the caller may change it between asks (a grasp search
        sets it while no trial has closed the hand, see
        :func:`graspbo.optimize.problem.plateau_spacing`). It is not stored in the state.
        """
        return self._spacing

    @spacing.setter
    def spacing(self, value: float) -> None:
        if not (np.isfinite(value) and 0.0 <= value < 1.0):
            raise ValueError(f"spacing must be in [0, 1), got {value!r}")
        self._spacing = float(value)

    @property
    def ask_timings(self) -> dict[str, float]:
        """Seconds the last ask spent in each phase of its model proposals (empty when it
        returned design or space-filling points): ``"hyperparameters"`` (learning them),
        ``"surrogate"`` (the GP and the acquisition's incumbent), the acquisition maximizer's
        ``"global"`` and ``"local"`` stages, and ``"feasibility"`` (the predicate's checks of
        its ranked points, with a feasibility predicate). For profiles: where an ask's time
        goes."""
        return dict(self._timer.seconds)

    @property
    def n_init(self) -> int:
        """Size of the initial design."""
        return self.settings.n_init

    def phase_after(self, n_pending: int) -> Phase:
        """``"init"`` while the ask after ``n_pending`` pending points returns a design point,
        then ``"bo"``."""
        return "init" if self.n_observations + n_pending < self.n_init else "bo"

    @property
    def hyperparameter_samples(self) -> FloatArray | None:
        """The last learned ``theta`` vectors ``(m, n_params)`` (see :class:`HyperPrior`)."""
        return None if self._learned is None else self._learned[1].copy()

    def design(self) -> FloatArray:
        """The initial design on the unit cube, shape ``(n_init, d)``."""
        if self._design is None:
            if self.feasible is None and self.preference is None:
                self._design = initial_design(self.settings.initial_design, self.space.dim,
                                              self.n_init, self._rng(_DESIGN, 0))
            else:
                self._design = self._feasible_points(self.n_init, _DESIGN, 0,
                                                      order="promising")
        return self._design

    # -- proposals --------------------------------------------------------------------------
    def _propose(self, q: int, pending: FloatArray) -> FloatArray:
        self._timer = PhaseTimer()
        n = self.n_observations
        start = n + len(pending)  # the design points already handed out are the pending ones
        from_design = (self.design()[start : start + q] if start < self.n_init
                       else np.empty((0, self.space.dim)))
        rest = q - len(from_design)
        if rest == 0:
            return from_design.copy()
        if n == 0 or float(np.std(self._y)) <= CONSTANT_Y_STD:
            # Nothing to model yet (no data, or every value equal: a flat GP whose EI only
            # seeks the box's corners): continue the space-filling sequence instead.
            skip = max(start, self.n_init)
            if self.feasible is None and self.preference is None:
                extra = sobol_points(self.space.dim, rest, self._rng(_DESIGN, 1), skip=skip)
            else:
                extra = self._feasible_points(rest, _DESIGN, 1, skip=skip - self.n_init,
                                              order="score")
            return np.vstack([from_design, extra])
        fantasized = np.vstack([pending, from_design])
        # The matrices are small (n <= a few hundred): a multithreaded BLAS only adds thread
        # traffic, 5-7x slower per ask when the simulator or another worker shares the cores.
        with threadpool_limits(limits=1, user_api="blas"):
            return np.vstack([from_design, self._model_points(rest, fantasized)])

    def _standardization(self, y: FloatArray) -> tuple[float, float]:
        """Centre and scale of the signed values ``sign * y``."""
        signed = self._sign * y
        std = float(np.std(signed))
        return float(signed.mean()), std if std > CONSTANT_Y_STD else 1.0

    def _standardized(self, y: FloatArray) -> FloatArray:
        centre, scale = self._standardization(y)
        standardized: FloatArray = (self._sign * y - centre) / scale
        return standardized

    def _thetas(self, *, keep: bool = True) -> FloatArray:
        """Hyperparameter samples for the current data, learned now unless cached; ``keep``
        caches newly learned ones (the chains' next start)."""
        n, k = self.n_observations, self.settings.relearn_every
        n_learn = n if n < self.n_init else n - (n - self.n_init) % k
        if self._learned is not None and self._learned[0] == n_learn:
            return self._learned[1]
        previous = self._learned[1] if self._learned is not None else None
        likelihood = MarginalLikelihood(self._u[:n_learn], self._standardized(self._y[:n_learn]),
                                        self.settings.prior, self._periodic)
        thetas = self._learner.learn(likelihood, self._rng(_LEARN, n_learn), previous)
        if keep:
            self._learned = (n_learn, thetas)
        return thetas

    def _acquisition(self, gp: GaussianProcess, y: FloatArray) -> tuple[Acquisition, FloatArray]:
        """The acquisition on ``gp`` (data ``gp.x``, standardized ``y``) and its incumbent:
        the best point, or with input noise the unscented incumbent."""
        if self._unscented is not None:
            expected = self._unscented.expected_mean(gp, gp.x)
            i = int(np.argmax(expected))
            return UnscentedExpectedImprovement(gp, float(expected[i]), self._unscented), gp.x[i]
        incumbent = gp.x[int(np.argmax(y))]
        if self.settings.acquisition == "ucb":
            return UpperConfidenceBound(gp, self.settings.beta), incumbent
        return LogExpectedImprovement(gp, float(np.max(y))), incumbent

    def robust_best(self) -> tuple[FloatArray, float, float]:
        """The unscented outcome: the evaluated point of best expected value under input noise.

        Among the told points, the one maximizing ``Σ_i w_i μ(x^i)``, the GP posterior mean
        (averaged over the hyperparameter samples) at the sigma points of
        :class:`~graspbo.bo.unscented.UnscentedTransform` for ``input_noise``, clipped to the
        box (Nogueira et al. 2016). Without input noise it is the point of best posterior mean.
        While every told value is the same, it is :attr:`best`. Calling it does not change
        later proposals.

        Returns
        -------
        x, y, expected
            The point ``(d,)`` in the space's units, its observed value, and its expected value
            ``Σ_i w_i μ(x^i)`` in the objective's units.

        Raises
        ------
        NoObservationsError
            Before the first ``tell``.
        """
        x_best, y_best = self.best
        if float(np.std(self._y)) <= CONSTANT_Y_STD:
            return x_best, y_best, y_best
        with threadpool_limits(limits=1, user_api="blas"):
            thetas = self._thetas(keep=self.next_phase == "bo")
            gp = GaussianProcess(self._u, self._standardized(self._y), thetas,
                                 self.settings.prior, self._periodic)
            transform = self._unscented or UnscentedTransform(
                np.zeros(self.space.dim), self.settings.unscented_kappa, self._periodic)
            expected = transform.expected_mean(gp, self._u)
        i = int(np.argmax(expected))
        centre, scale = self._standardization(self._y)
        value = self._sign * (centre + scale * float(expected[i]))
        return self._x[i].copy(), float(self._y[i]), value

    def _model_points(self, q: int, pending: FloatArray) -> FloatArray:
        """``q`` points from the model, fantasizing values at ``pending`` and at each new one."""
        n = self.n_observations
        timer = self._timer
        with timer.phase("hyperparameters"):
            thetas = self._thetas()
        x = self._u
        y = self._standardized(self._y)
        prior = self.settings.prior
        lie_floor = float(np.min(y))
        if len(pending):
            x, y = np.vstack([x, pending]), np.concatenate([y, self._lies(x, y, pending,
                                                                             thetas, lie_floor)])
        out = []
        for j in range(q):
            with timer.phase("surrogate"):
                gp = GaussianProcess(x, y, thetas, prior, self._periodic)
                acquisition, incumbent = self._acquisition(gp, y)
            rng = self._rng(_ACQ, n * 1024 + j)
            found = maximize_acquisition(acquisition, x, incumbent, rng, self.settings.search,
                                         None if self.feasible is None else self.feasible_mask,
                                         self.known_infeasible(), self._spacing, timer,
                                         self._periodic)
            u = found if found is not None else self._feasible_points(1, _ACQ, n * 1024 + j)[0]
            out.append(u)
            if j + 1 < q:
                lie = self._lies(x, y, u[None, :], thetas, lie_floor, gp)
                x, y = np.vstack([x, u]), np.concatenate([y, lie])
        return np.array(out)

    def _lies(
        self, x: FloatArray, y: FloatArray, points: FloatArray, thetas: FloatArray,
        floor: float, gp: GaussianProcess | None = None,
    ) -> FloatArray:
        if self.settings.batch_strategy == "constant_liar":
            return np.full(len(points), floor)
        gp = gp if gp is not None else GaussianProcess(x, y, thetas, self.settings.prior,
                                                       self._periodic)
        lies: FloatArray = gp.predict(points).mean.mean(axis=0)
        return lies

    # -- state ------------------------------------------------------------------------------
    def _settings(self) -> dict[str, Any]:
        return self.settings.to_dict()

    @classmethod
    def _from_settings(
        cls, space: Space, seed: int, direction: Direction, settings: dict[str, Any]
    ) -> BayesianOptimizer:
        restored = BOSettings.from_dict(settings)
        kwargs = {f.name: getattr(restored, f.name) for f in dataclasses.fields(restored)}
        return cls(space, seed=seed, direction=direction, **kwargs)

    def _extra_state(self) -> dict[str, Any]:
        if self._learned is None:
            return {}
        return {"learned_at": self._learned[0], "thetas": self._learned[1].tolist()}

    def _load_extra_state(self, extra: dict[str, Any]) -> None:
        if extra:
            self._learned = (int(extra["learned_at"]), np.array(extra["thetas"], dtype=float))
