"""The equal-executions benchmark's accounting: budgets, the check's rule, shared lifts."""

import json
from dataclasses import asdict

import pytest

import equal_executions as bench
from graspbo.optimize.budget import CANDIDATES, check_attempts
from graspbo.store import TrialRecord


def trial(index: int, y: float) -> TrialRecord:
    return TrialRecord(index=index, phase="bo", x=(0.0,), y=y, components={},
                       pose={"position": [0, 0, 0], "orientation": [0, 0, 0, 1]})


class CountingWorld:
    """A perturbed world whose verdicts are given, counting the lifts made."""

    def __init__(self, verdicts):
        self.verdicts = verdicts
        self.calls = []

    def lift(self, pose, *, attempt=0):
        self.calls.append(attempt)

        class Result:
            success = self.verdicts(len(self.calls), attempt)

        return Result()


def lifts_with(world):
    lifts = bench.Lifts.__new__(bench.Lifts)
    lifts.world, lifts.done = world, {}
    return lifts


@pytest.mark.parametrize("budget", bench.BUDGETS)
def test_every_execution_is_counted(budget):
    for attempts in bench.ATTEMPTS:
        trials = bench.trials_of(budget, attempts)
        spent = trials + (CANDIDATES * attempts + 1 if attempts else 0)
        assert spent == budget
    # every budget's default check size is among those measured
    assert check_attempts(budget) in bench.ATTEMPTS


def test_a_lift_is_made_once_per_trial_and_attempt():
    world = CountingWorld(lambda call, attempt: attempt % 2 == 1)
    lifts = lifts_with(world)
    first = trial(0, 0.5)
    assert lifts.count(first, range(1, 4)) == 2  # attempts 1 and 3
    assert lifts.count(first, range(1, 6)) == 3  # 1, 3, 5: only 4 and 5 are new
    assert world.calls == [1, 2, 3, 4, 5]


def test_the_answer_lifts_most_often_then_has_the_higher_y(monkeypatch):
    trials = [trial(0, 0.9), trial(1, 0.6), trial(2, 0.7)]
    monkeypatch.setattr(bench, "candidates", lambda problem, given, count: list(given))
    lifted = {0: {1}, 1: {1, 2}, 2: {1, 2}}  # trial -> attempts it lifts in
    world = CountingWorld(lambda call, attempt: False)
    lifts = lifts_with(world)
    lifts.done = {(i, a): a in lifted[i] for i in lifted for a in range(1, 6)}
    answer, check = bench.checked_answer(None, lifts, trials, attempts=2)
    assert (answer.index, check) == (2, 2)  # 1 and 2 both lift twice: 2 has the higher y
    answer, check = bench.checked_answer(None, lifts, trials, attempts=1)
    assert (answer.index, check) == (0, 1)  # all lift once: the highest y
    answer, check = bench.checked_answer(None, lifts, trials, attempts=0)
    assert (answer.index, check) == (0, 0)  # no check: the best-y trial
    assert world.calls == []  # every lift was known


def result(strategy, seed, fresh):
    """A run whose answer at every budget and check size lifts ``fresh(budget, attempts)``."""
    answers = [bench.Answer(b, a, bench.trials_of(b, a), 0, 0.5, 0, fresh(b, a))
               for b in bench.BUDGETS for a in bench.ATTEMPTS]
    return bench.RunResult("mug", strategy, seed, True, answers, 1.0, 0,
                           {str(b): 0.5 for b in bench.BUDGETS})


def test_the_share_chosen_lifts_most_and_ties_go_to_more_trials():
    # lifts grow with the check up to 2 attempts a candidate at every budget, then stay
    runs = [result("graspbo", s, lambda b, a: min(a, 2) + 2) for s in range(3)]
    _, chosen = bench.share_table(runs)
    assert all(check_attempts(b, chosen) >= 2 for b in bench.BUDGETS)
    smaller = [s for s in bench.SHARES if s < chosen]
    assert all(any(check_attempts(b, s) < 2 for b in bench.BUDGETS) for s in smaller)


def test_the_paired_lead_is_the_mean_difference_of_lift_rates():
    runs = ([result("graspbo", s, lambda b, a: 5) for s in range(4)]
            + [result("tpe", s, lambda b, a, s=s: s) for s in range(4)])
    text = bench.paired(runs, "tpe", 70, 0, 3)
    mean = sum(5 - s for s in range(4)) / 4 / len(bench.FRESH)
    assert text.startswith(f"{100 * mean:+.0f} [")


def test_runs_survive_a_line_cut_short(tmp_path):
    path = tmp_path / "runs.jsonl"
    run = result("graspbo", 0, lambda b, a: 3)
    path.write_text(json.dumps(asdict(run)) + "\n" + json.dumps(asdict(run))[:40])
    assert bench.load_runs(path) == [run]
