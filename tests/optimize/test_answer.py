"""A run's answer: rebuilt from the store as the check chose it, and led with by the summary."""

from __future__ import annotations

import numpy as np
import pytest
from rich.console import Console

from graspbo.cli.run_summary import summary_table
from graspbo.optimize import GraspProblem, OptimizeConfig, run_and_check, summarize
from graspbo.optimize.answer import run_answer
from graspbo.outcome import LiftResult
from graspbo.store import RunStore, TrialRecord, best_trial


def _config(**changes) -> OptimizeConfig:
    settings = {"object": "analytic", "mode": "free", "n_init": 4, "iterations": 6, "seed": 3,
                "robustness_candidates": 3, "robustness_attempts": 3}
    return OptimizeConfig(**{**settings, **changes})


def _lifts_but_the_highest(executor):
    """Make every lift of the pose nearest the sweet spot (the highest y) fail, the others hold:
    the check's answer is then not the best-y trial."""
    def lift(pose) -> LiftResult:
        best = np.linalg.norm(pose.position - executor.sweet_spot) < executor.best_distance + 1e-9
        return LiftResult(success=not best, rise=0.0 if best else 0.1, slip=0.0,
                          reason="dropped" if best else None)

    executor.lift = lift


def _table_text(summary) -> list[str]:
    console = Console(width=240, record=True)
    console.print(summary_table(summary))
    return console.export_text().splitlines()


def test_the_stored_answer_is_the_checks_and_the_summary_leads_with_it(
        tmp_path, analytic_executor) -> None:
    problem = GraspProblem(_config(), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        run_and_check(problem, store, "probe")
        trials = store.trials("probe")
        analytic_executor.best_distance = min(
            float(np.linalg.norm(np.asarray(t.pose["position"]) - analytic_executor.sweet_spot))
            for t in trials if t.y == best_trial(trials).y)
        _lifts_but_the_highest(analytic_executor)
        checked = run_and_check(problem, store, "r")
        answer = run_answer(store, "r")
        summary = summarize(problem, checked, tmp_path / "files", store_path=tmp_path / "x.db")
    assert checked.report is not None and checked.report.answer is not None
    best = checked.result.best
    assert answer.source == "robustness_check"
    assert answer.trial.index == checked.report.answer.trial != best.index
    assert answer.check == checked.report.answer and answer.best.index == best.index
    assert summary["answer"] == answer.as_dict()
    assert summary["answer"]["pose"]["quaternion"] == answer.trial.pose["orientation"]
    assert summary["lift"]["trial"] == answer.trial.index  # the lift test lifts the answer
    lines = _table_text(summary)
    rows = [line for line in lines[1:] if "│" in line]
    assert f"trial #{answer.trial.index} " in rows[0] and "answer" in rows[0]
    assert f"lifts {answer.check.lifts} of 3" in rows[0]
    assert "position" in rows[1] and "quaternion" in rows[2] and "parameters" in rows[3]
    best_row = next(line for line in rows if "best y" in line)
    assert f"trial #{best.index}" in best_row and "not the answer" in best_row
    lift_row = next(line for line in rows if line.startswith("│ lift test"))
    assert f"trial #{answer.trial.index}: " in lift_row


def test_candidates_are_listed_most_lifts_first(tmp_path, analytic_executor) -> None:
    summary = {"object": "o", "mode": "free", "objective": "gr", "run": "r",
               "answer": {"source": "robustness_check", "trial": 7, "phase": "bo", "y": 0.5,
                          "pose": {"position": [0, 0, 0.2], "quaternion": [0, 0, 0, 1],
                                   "params": {"x": 0.0}},
                          "lifts": 5, "attempts": 5, "lift_rate_interval": [0.48, 1.0],
                          "perturbation": "p", "note": None,
                          "best_y": {"trial": 2, "y": 0.9, "phase": "init"}},
               "first_trial_above_0_5": None, "n_trials": 9, "wall_time_s": 1.0,
               "simulation_time_s": 0.5, "optimizer_time_s": 0.4, "lift_time_s": 0.1,
               "lift": None,
               "robustness": {"summary": "trial #7 lifts 5 of 5", "candidates": [
                   {"trial": trial, "y": y, "lifts": lifts, "attempts": 5,
                    "lift_rate_interval": [0.0, 1.0]}
                   for trial, y, lifts in ((0, 0.9, 2), (2, 0.95, 2), (7, 0.5, 5), (6, 0.6, 3))]}}
    rows = [line for line in _table_text(summary) if "  trial #" in line]
    assert [row.split("trial #")[1].split()[0] for row in rows] == ["7", "6", "2", "0"]


def test_a_run_without_a_check_answers_with_its_best_y_and_says_so(
        tmp_path, analytic_executor) -> None:
    problem = GraspProblem(_config(robustness_attempts=0), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r")
        answer = run_answer(store, "r")
    assert answer.source == "best_y" and answer.check is None and answer.note is None
    assert answer.trial.index == checked.result.best.index == answer.best.index
    assert answer.as_dict()["lifts"] is None
    assert "(best y; not checked)" in answer.headline()


def test_an_unfinished_check_answers_with_the_best_y_and_names_why(
        tmp_path, analytic_executor) -> None:
    problem = GraspProblem(_config(), executor=analytic_executor)

    def stop_after_the_first_lift(done: int, planned: int, worlds: int) -> None:
        if done == 1:
            raise KeyboardInterrupt

    with RunStore(tmp_path / "runs.db") as store:
        with pytest.raises(KeyboardInterrupt):
            run_and_check(problem, store, "r", on_check_attempt=stop_after_the_first_lift)
        answer = run_answer(store, "r")
    assert answer.source == "best_y" and answer.note == "check not finished"
    assert "(best y; check not finished)" in answer.headline()


def test_the_answers_parameters_come_in_the_pose_spaces_order(tmp_path) -> None:
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"})
        params = {"roll": 0.3, "stiffness": 0.5, "x": 0.1, "y": 0.2, "z": 0.4}
        store.append_trial("r", TrialRecord(index=0, phase="init", x=(0.0,), y=0.5,
                                            pose={"position": [0, 0, 0],
                                                  "orientation": [0, 0, 0, 1],
                                                  "params": params}))
        answer = run_answer(store, "r")
    assert list(answer.params) == ["x", "y", "z", "roll", "stiffness"]
    assert answer.params == params
