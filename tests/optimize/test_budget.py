"""An execution budget split between trials, the check and the lift test."""

import pytest

from graspbo.optimize import OptimizeConfig
from graspbo.optimize.budget import (
    CANDIDATES,
    CHECK_SHARE,
    MIN_TRIALS,
    check_attempts,
    split_executions,
)
from graspbo.optimize.config import for_executions


def test_a_split_spends_exactly_its_budget():
    for executions in range(MIN_TRIALS + 1, 400):
        split = split_executions(executions)
        assert split.trials + split.check_lifts + 1 == executions
        assert split.trials >= MIN_TRIALS
        assert 0 < split.n_init <= min(20, split.trials // 2)
        assert split.candidates in (0, CANDIDATES)
        assert (split.candidates == 0) == (split.attempts == 0)


def test_the_check_takes_its_share_to_within_rounding():
    for executions in range(60, 400):
        lifts = split_executions(executions).check_lifts
        assert abs(lifts - CHECK_SHARE * executions) <= CANDIDATES / 2


def test_more_executions_never_buy_a_smaller_check():
    attempts = [check_attempts(n) for n in range(MIN_TRIALS + 1, 500)]
    assert attempts == sorted(attempts)
    assert check_attempts(100, share=0.0) == 0


@pytest.mark.parametrize("bad", [0, MIN_TRIALS, -3, 7.5, True])
def test_a_budget_too_small_or_not_a_count_is_refused(bad):
    with pytest.raises(ValueError, match="executions"):
        split_executions(bad)


def test_a_config_for_executions_counts_every_grasp():
    config = for_executions(70, object="lego", mode="free")
    made = (config.n_trials + config.robustness_candidates * config.robustness_attempts + 1)
    assert made == 70 == config.executions == config.executions_at_most
    assert config.robustness_extension == 0


def test_grasps_at_most_by_hand():
    # the default run: 70 trials, 5 x 5 check lifts, the lift test
    assert OptimizeConfig(object="lego").executions_at_most == 96
    # an extension of 10: its trials and a second check of up to 5 new candidates
    assert OptimizeConfig(object="lego", robustness_extension=10).executions_at_most == 131
    assert OptimizeConfig(object="lego", lift_best=False).executions_at_most == 70
    assert OptimizeConfig(object="lego", robustness_attempts=0).executions_at_most == 71


@pytest.mark.parametrize(("fields", "words"), [
    ({"n_init": 5}, "n_init"),
    ({"robustness_attempts": 3}, "robustness_attempts"),
])
def test_for_executions_refuses_a_budget_set_twice(fields, words):
    with pytest.raises(ValueError, match=words):
        for_executions(70, object="lego", **fields)


def test_a_config_over_its_budget_is_refused():
    with pytest.raises(ValueError, match="over the budget of 80"):
        OptimizeConfig(object="lego", executions=80)  # the default run makes up to 96
    with pytest.raises(ValueError, match="lift test"):
        OptimizeConfig(object="lego", executions=200, lift_best=False)


def test_the_grasps_made_are_the_trials_every_distinct_check_lift_and_the_lift_test():
    from graspbo.optimize.checked_run import CheckedRun
    from graspbo.optimize.loop import LoopResult
    from graspbo.optimize.robustness import CandidateRobustness, RobustnessReport
    from graspbo.optimize.summary import executions_made
    from graspbo.store import TrialRecord

    trials = [TrialRecord(index=i, phase="init", x=(0.0,), y=0.1 * i) for i in range(9)]
    report = RobustnessReport((CandidateRobustness(8, 0.8, 2, 3),
                               CandidateRobustness(7, 0.7, 3, 3)), None, "none")
    checked = CheckedRun(LoopResult("run", trials, 0, 0.0), report)
    made = executions_made(checked, True, 20)
    assert made == {"trials": 9, "check_lifts": 6, "lift_test": 1, "total": 16, "budget": 20}
    bare = executions_made(CheckedRun(LoopResult("run", trials, 0, 0.0), None), False, None)
    assert bare["total"] == 9 and bare["budget"] is None
