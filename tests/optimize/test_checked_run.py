"""A run and its check, extended once when the check's answer does not lift every time."""

from __future__ import annotations

import pytest

from graspbo.optimize import GraspProblem, OptimizeConfig, run_and_check, summarize
from graspbo.outcome import LiftResult
from graspbo.store import RunStore

N_INIT, ITERATIONS, EXTENSION = 4, 6, 5


def _config(**changes) -> OptimizeConfig:
    settings = {"object": "analytic", "mode": "free", "n_init": N_INIT,
                "iterations": ITERATIONS, "seed": 3, "robustness_candidates": 2,
                "robustness_attempts": 3, "robustness_extension": EXTENSION}
    return OptimizeConfig(**{**settings, **changes})


class Lifts:
    """A world whose lifts fail until the run passes its first budget."""

    def __init__(self) -> None:
        self.extended = False
        self.calls = 0

    def on_trial(self, trial, best, total) -> None:
        self.extended |= trial.index >= N_INIT + ITERATIONS

    def lift(self, pose) -> LiftResult:
        self.calls += 1
        return LiftResult(success=self.extended, rise=0.1 if self.extended else 0.0, slip=0.0,
                          reason=None if self.extended else "dropped")


def test_an_answer_that_always_lifts_ends_the_run(tmp_path, analytic_executor) -> None:
    problem = GraspProblem(_config(), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r")
        statuses = store.get_run("r").status, store.get_run("r/robustness").status
    assert len(checked.result.trials) == N_INIT + ITERATIONS and checked.extended == 0
    assert checked.report is not None and checked.report.a_candidate_always_lifts
    assert checked.first_report is None
    assert statuses == ("finished", "finished")


def test_an_answer_that_drops_extends_the_run_once(tmp_path, analytic_executor) -> None:
    world = Lifts()
    analytic_executor.lift = world.lift
    problem = GraspProblem(_config(), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r", on_trial=world.on_trial)
        attempts, lifted = store.trials("r/robustness"), world.calls
        statuses = store.get_run("r").status, store.get_run("r/robustness").status
        summary = summarize(problem, checked, tmp_path / "files", store_path=tmp_path / "x.db")
    budget = N_INIT + ITERATIONS
    assert len(checked.result.trials) == budget + EXTENSION and checked.extended == EXTENSION
    assert checked.first_report is not None and not checked.first_report.a_candidate_always_lifts
    assert checked.report is not None and checked.report.answer is not None
    # The first check saw the first budget only; the answer now is an extension trial.
    assert all(c.trial < budget for c in checked.first_report.candidates)
    assert checked.report.answer.trial >= budget and checked.report.a_candidate_always_lifts
    first = {c.trial for c in checked.first_report.candidates}
    assert first <= {c.trial for c in checked.report.candidates}  # checked again, for free
    # Attempts of a grasp checked twice are stored once and reused.
    keys = [(int(t.components["trial"]), int(t.components["attempt"])) for t in attempts]
    assert len(keys) == len(set(keys)) == lifted
    assert statuses == ("finished", "finished")
    assert summary["extended_trials"] == EXTENSION and summary["n_trials"] == budget + EXTENSION
    assert summary["first_check"] == checked.first_report.summary()
    assert summary["answer_trial"] == checked.report.answer.trial


def test_the_extended_check_keeps_a_better_first_answer(tmp_path, analytic_executor) -> None:
    calls: list[bool] = []

    def lift(pose) -> LiftResult:  # 1 of 3 attempts holds in the first check, none after it
        held = len(calls) % 3 == 0 and len(calls) < 6
        calls.append(held)
        return LiftResult(success=held, rise=0.0, slip=0.0, reason=None if held else "dropped")

    analytic_executor.lift = lift
    problem = GraspProblem(_config(), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r")
    assert checked.extended == EXTENSION and checked.first_report is not None
    assert checked.first_report.answer is not None and checked.first_report.answer.lifts == 1
    assert checked.report is not None and checked.report.answer is not None
    assert checked.report.answer == checked.first_report.answer
    assert len(checked.report.candidates) > len(checked.first_report.candidates)


@pytest.mark.parametrize("extends", [False, True])
def test_a_finished_run_shown_again_is_not_run_again(tmp_path, analytic_executor,
                                                    extends: bool) -> None:
    world = Lifts()
    world.extended = not extends  # every lift holds: no extension
    analytic_executor.lift = world.lift
    with RunStore(tmp_path / "runs.db") as store:
        done = run_and_check(GraspProblem(_config(), executor=analytic_executor), store, "r",
                             on_trial=world.on_trial)
        calls, executed = world.calls, analytic_executor.calls
        again = run_and_check(GraspProblem(_config(), executor=analytic_executor), store, "r",
                              resume=True, on_trial=world.on_trial)
    assert done.extended == (EXTENSION if extends else 0)
    assert (again.report, again.extended) == (done.report, done.extended)
    assert (world.calls, analytic_executor.calls) == (calls, executed)  # nothing lifted, run


def test_a_short_run_is_extended_by_at_most_its_budget(tmp_path, analytic_executor) -> None:
    world = Lifts()  # never lifts: every run is extended
    analytic_executor.lift = world.lift
    config = _config(n_init=2, iterations=1, robustness_extension=20)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(GraspProblem(config, executor=analytic_executor), store, "r")
    assert checked.extended == 3 and len(checked.result.trials) == 6


def test_no_extension_when_it_is_off(tmp_path, analytic_executor) -> None:
    world = Lifts()
    analytic_executor.lift = world.lift
    problem = GraspProblem(_config(robustness_extension=0), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r", on_trial=world.on_trial)
        statuses = store.get_run("r").status, store.get_run("r/robustness").status
    assert len(checked.result.trials) == N_INIT + ITERATIONS and checked.extended == 0
    assert checked.report is not None and not checked.report.a_candidate_always_lifts
    assert statuses == ("finished", "finished")


class Interrupted(Exception):
    pass


@pytest.mark.parametrize("hyperparameters", ["map", "mcmc"])
@pytest.mark.parametrize("stop_at", [N_INIT + ITERATIONS - 1, N_INIT + ITERATIONS + 2])
def test_a_run_killed_before_or_during_its_extension_resumes_to_the_same_trials(
        tmp_path, analytic_executor, stop_at: int, hyperparameters: str) -> None:
    # The resumed run replays its stored trials (MCMC chains included), so it repeats them.
    world = Lifts()
    analytic_executor.lift = world.lift

    def config() -> OptimizeConfig:
        return _config(hyperparameters=hyperparameters)

    with RunStore(tmp_path / "runs.db") as store:
        whole = run_and_check(GraspProblem(config(), executor=analytic_executor), store, "a",
                              on_trial=world.on_trial)

        world.extended = False

        def crash(trial, best, total) -> None:
            world.on_trial(trial, best, total)
            if trial.index == stop_at:
                raise Interrupted

        with pytest.raises(Interrupted):
            run_and_check(GraspProblem(config(), executor=analytic_executor), store, "b",
                          on_trial=crash)
        assert store.get_run("b").status == "running"
        world.extended = stop_at >= N_INIT + ITERATIONS
        resumed = run_and_check(GraspProblem(config(), executor=analytic_executor), store,
                                "b", resume=True, on_trial=world.on_trial)
    assert [t.x for t in resumed.result.trials] == [t.x for t in whole.result.trials]
    assert resumed.result.replayed_trials == stop_at + 1
    assert whole.result.replayed_trials is None  # not resumed
    assert resumed.extended == whole.extended == EXTENSION
    assert resumed.report == whole.report
