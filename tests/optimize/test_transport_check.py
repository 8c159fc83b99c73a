"""The robustness check with the transport test: attempts carried, not only lifted."""

from __future__ import annotations

import math

import pytest

from graspbo.cli.run_summary import answer_text
from graspbo.optimize import GraspProblem, OptimizeConfig, run_and_check
from graspbo.optimize.answer import run_answer
from graspbo.outcome import LiftResult, TransportResult
from graspbo.store import RunStore


def _config(**changes) -> OptimizeConfig:
    settings = {"object": "analytic", "mode": "free", "n_init": 4, "iterations": 4, "seed": 3,
                "robustness_candidates": 2, "robustness_attempts": 4, "check_test": "transport",
                "cross_check": False}
    return OptimizeConfig(**{**settings, **changes})


class Carries:
    """Every lift holds; every other carry drops; the carries that hold went a quarter turn
    to the left, the wrist the other way."""

    def __init__(self) -> None:
        self.carried = 0

    def transport(self, pose) -> TransportResult:
        self.carried += 1
        held = self.carried % 2 == 1
        return TransportResult(success=held, slip=0.001 if held else 0.05, turn=0.01,
                               reason=None if held else "slipped",
                               lift=LiftResult(True, 0.1, 0.0),
                               heading=math.pi / 2 if held else 0.0,
                               wrist_sense=-1.0 if held else 1.0)


def test_a_transport_check_counts_carries_and_says_so(tmp_path, analytic_executor) -> None:
    carries = Carries()
    analytic_executor.transport = carries.transport
    problem = GraspProblem(_config(), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r")
        attempts = store.trials("r/robustness")
        child = store.get_run("r/robustness")
        answer = run_answer(store, "r")
    report = checked.report
    assert report is not None and report.test == "transport" and report.answer is not None
    assert carries.carried == len(attempts) == 8  # 2 candidates x 4 attempts, no lift test
    assert [a.y for a in attempts] == [1.0, 0.0] * 4
    assert attempts[1].failure == "slipped" and attempts[1].components["carry_slip"] == 0.05
    carried = attempts[0].components  # which carry each attempt took is stored with it
    assert carried["carry_heading_deg"] == pytest.approx(90.0)
    assert carried["carry_wrist_sense"] == -1.0
    assert attempts[1].components["carry_heading_deg"] == 0.0
    assert child.config["test"] == "transport"
    assert report.answer.lifts == 2 and "carried 2 of 4" in report.summary()
    assert answer.test == "transport" and answer.check == report.answer
    assert ", carried 2 of 4 (" in answer_text(answer.as_dict())


def test_a_robot_without_a_transport_test_is_not_carried(tmp_path, analytic_executor) -> None:
    problem = GraspProblem(_config(robustness_attempts=2), executor=analytic_executor)
    with RunStore(tmp_path / "runs.db") as store:
        checked = run_and_check(problem, store, "r")
        attempts = store.trials("r/robustness")
    assert checked.report is not None and checked.report.answer is not None
    assert checked.report.answer.lifts == 0
    assert {a.failure for a in attempts} == {"no transport test"}
