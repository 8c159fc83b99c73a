"""An execution budget split between the search and the robustness check.

On a robot every trial, every lift of the robustness check and the final lift test is a grasp
made. ``graspbo optimize --executions N`` gives the check :data:`CHECK_SHARE` of the ``N``
executions (:data:`CANDIDATES` candidates lifted the same number of times each), one to the
lift test, and the rest to the trials. The share is the one that made the answers lift most
often in fresh perturbed placements at 70 and 100 executions (``bench/equal_executions.py``,
docs/bench_executions.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from graspbo.choices import DEFAULT_N_INIT

#: Distinct grasps the check lifts.
CANDIDATES = 5
#: Share of the executions the check makes: the share whose answers lifted most often in
#: fresh placements, 70 and 100 executions pooled, five objects x 10 seeds (440 of 500;
#: 5-25 % within 18 lifts of each other; docs/bench_executions.md).
CHECK_SHARE = 0.25
#: Trials a budget must leave the search at least.
MIN_TRIALS = 4


@dataclass(frozen=True)
class ExecutionSplit:
    """How ``executions`` grasps are spent: trials (``n_init`` of them the initial design),
    ``candidates`` x ``attempts`` check lifts and one lift test."""

    executions: int
    n_init: int
    iterations: int
    candidates: int
    attempts: int

    @property
    def trials(self) -> int:
        """Trials of the search."""
        return self.n_init + self.iterations

    @property
    def check_lifts(self) -> int:
        """Lifts the check makes at most (fewer when fewer grasps closed the hand)."""
        return self.candidates * self.attempts


def check_attempts(executions: int, share: float = CHECK_SHARE) -> int:
    """Perturbed lifts of each candidate a budget of ``executions`` pays for: ``share`` of it
    over :data:`CANDIDATES` candidates, rounded, and fewer when the trials would drop below
    :data:`MIN_TRIALS`."""
    attempts = max(0, round(share * executions / CANDIDATES))
    while attempts > 0 and executions - CANDIDATES * attempts - 1 < MIN_TRIALS:
        attempts -= 1
    return attempts


def split_executions(executions: int) -> ExecutionSplit:
    """The split of ``executions`` grasps (:func:`check_attempts`; the initial design at most
    :data:`~graspbo.choices.DEFAULT_N_INIT` and half the trials).

    Raises
    ------
    ValueError
        When ``executions`` is not an integer of at least ``MIN_TRIALS + 1`` (the trials and
        the lift test).
    """
    if isinstance(executions, bool) or int(executions) != executions \
            or executions < MIN_TRIALS + 1:
        raise ValueError(f"executions must be an integer of at least {MIN_TRIALS + 1} (trials "
                         f"and the lift test), got {executions}")
    attempts = check_attempts(executions)
    trials = executions - 1 - CANDIDATES * attempts
    n_init = min(DEFAULT_N_INIT, trials // 2)
    return ExecutionSplit(executions, n_init, trials - n_init,
                          CANDIDATES if attempts else 0, attempts)


__all__ = ["CANDIDATES", "CHECK_SHARE", "ExecutionSplit", "check_attempts", "split_executions"]
