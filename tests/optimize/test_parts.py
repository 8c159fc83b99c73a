"""A run's settings in parts: each validated once, and the scoring's friction used once."""

import pytest

from graspbo.grasp import RAW_REFERENCES, QualityWeights
from graspbo.optimize import OptimizeConfig
from graspbo.optimize.parts import MAX_SEED, ScoringSpec, SearchSpec
from graspbo.service.config import StudyConfig

BOX = {"bounds_lower": (-0.04, -0.03, 0.0), "bounds_upper": (0.04, 0.03, 0.1),
       "center": (0.0, 0.0, 0.05)}


def test_a_config_gives_its_parts():
    config = OptimizeConfig(object="lego", mode="free", n_init=4, iterations=6, seed=2,
                            strategy="robust", robustness_attempts=3)
    assert config.search == SearchSpec("robust", "bo", "mcmc", "pose", 4, 6, 2)
    assert config.search.n_trials == config.n_trials == 10
    assert config.scoring.weights == QualityWeights.of(config.weights)
    assert config.check.checking and config.check.attempts == 3
    assert not OptimizeConfig(lift_best=False).check.checking


@pytest.mark.parametrize(("changes", "words"), [
    ({"n_init": 0}, "init must be an integer >= 1"),
    ({"iterations": -1}, "iterations must be an integer >= 0"),
    ({"seed": MAX_SEED + 1}, "seed must be an integer from 0"),
    ({"optimizer": "annealing"}, "optimizer must be one of"),
    ({"strategy": "greedy"}, "strategy must be one of"),
])
def test_the_search_part_refuses_what_a_run_and_a_study_both_refuse(changes, words):
    with pytest.raises(ValueError, match=words):
        OptimizeConfig(**changes)
    study = {key: value for key, value in changes.items() if key != "strategy"}
    if study:
        with pytest.raises(ValueError, match=words):
            StudyConfig(**BOX, **study)


def test_a_study_searches_and_scores_with_the_same_parts():
    study = StudyConfig(**BOX, n_init=3, iterations=4, seed=9, alpha=0.5)
    assert study.search == SearchSpec("paper", "bo", "mcmc", "pose", 3, 4, 9)
    evaluation = study.evaluation()
    assert evaluation.alpha == 0.5
    assert evaluation.mu == study.scoring.friction and evaluation.edges == study.scoring.cone_edges


def test_the_scoring_part_builds_its_evaluation_with_its_friction():
    scoring = ScoringSpec("gr", QualityWeights(), friction=0.3, cone_edges=6)
    evaluation = scoring.evaluation(RAW_REFERENCES)
    assert (evaluation.mu, evaluation.edges, evaluation.kind) == (0.3, 6, "gr")
