"""A gated grasp search keeps its spacing from the trials until one closes the hand."""

from __future__ import annotations

import pytest

from graspbo.bo import BayesianOptimizer
from graspbo.optimize import GraspProblem, OptimizeConfig, run_loop
from graspbo.optimize.problem import PLATEAU_SPACING, plateau_spacing
from graspbo.store import RunStore, TrialRecord


def trial(index: int, closed: bool) -> TrialRecord:
    return TrialRecord(index=index, phase="bo", x=(0.0, 0.0, 0.0, 0.0), y=0.05,
                       components={"Q_f": 1.0 if closed else 0.0})


@pytest.mark.parametrize("strategy", ["graspbo", "robust"])
def test_gated_searches_space_out_until_the_first_closure(strategy: str) -> None:
    config = OptimizeConfig(object="analytic", strategy=strategy)
    assert plateau_spacing(config.search, []) == PLATEAU_SPACING
    assert plateau_spacing(config.search, [trial(0, False), trial(1, False)]) == PLATEAU_SPACING
    assert plateau_spacing(config.search, [trial(0, False), trial(1, True)]) == 0.0


def test_the_papers_plain_search_never_spaces_out() -> None:
    config = OptimizeConfig(object="analytic", strategy="paper")
    assert plateau_spacing(config.search, [trial(0, False)]) == 0.0


def test_the_loop_sets_the_spacing_before_every_ask(tmp_path, analytic_executor,
                                                    monkeypatch) -> None:
    seen: list[tuple[int, float]] = []
    ask = BayesianOptimizer.ask

    def recording_ask(self, *args, **kwargs):
        seen.append((self.n_observations, self.spacing))
        return ask(self, *args, **kwargs)

    monkeypatch.setattr(BayesianOptimizer, "ask", recording_ask)
    config = OptimizeConfig(object="analytic", mode="free", n_init=4, iterations=4, seed=1,
                            hyperparameters="map")
    with RunStore(tmp_path / "runs.db") as store:
        trials = run_loop(GraspProblem(config, executor=analytic_executor), store, "r").trials
    closed = [t.components.get("Q_f") == 1.0 for t in trials]
    expected = [(n, 0.0 if any(closed[:n]) else PLATEAU_SPACING) for n in range(len(trials))]
    assert seen == expected
    assert PLATEAU_SPACING in dict(seen).values() and 0.0 in dict(seen).values()
