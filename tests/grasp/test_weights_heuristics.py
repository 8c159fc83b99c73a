"""Q_m weights and the AR / CR / CP heuristics."""

from __future__ import annotations

import itertools
import math

import pytest

from graspbo.grasp import (
    COLLISION_PENALTY,
    GraspMetrics,
    QualityWeights,
    approximation_reward,
    collision_penalty,
    contact_reward,
)

METRICS = GraspMetrics(iso=0.2, eps=0.4, vol=0.6, uni=0.8, force_closure=True)


def test_default_weights_are_the_papers_epsilon_setting():
    assert QualityWeights().as_tuple() == (0.0, 1.0, 0.0, 0.0)
    assert QualityWeights().combine(METRICS) == 0.4


def test_combine_is_the_weighted_sum():
    weights = QualityWeights(iso=0.1, eps=0.2, vol=0.3, uni=0.4)
    assert weights.combine(METRICS) == pytest.approx(0.1 * 0.2 + 0.2 * 0.4 + 0.3 * 0.6 + 0.4 * 0.8)


@pytest.mark.parametrize(("name", "value"), [("iso", 0.2), ("eps", 0.4), ("vol", 0.6),
                                             ("uni", 0.8)])
def test_single_puts_all_weight_on_one_metric(name, value):
    assert QualityWeights.single(name).combine(METRICS) == value


def test_four_five_and_six_weights_keep_their_format():
    assert QualityWeights.parse("0,0,0,0.5,0.5").as_tuple() == (0.0, 0.0, 0.0, 0.5, 0.5)
    six = QualityWeights.parse("0,0,0,0.5,0.2,0.3")
    assert six.as_tuple() == (0.0, 0.0, 0.0, 0.5, 0.2, 0.3)
    assert QualityWeights.of(six.as_tuple()) == six
    assert QualityWeights.of((0.0, 0.0, 0.0, 0.5, 0.0, 0.5)).as_tuple() == (
        0.0, 0.0, 0.0, 0.5, 0.0, 0.5)
    metrics = GraspMetrics(iso=0.2, eps=0.4, vol=0.6, uni=0.8, force_closure=True, sup=0.5,
                           res=0.1)
    assert six.combine(metrics) == pytest.approx(0.5 * 0.8 + 0.2 * 0.5 + 0.3 * 0.1)
    assert QualityWeights.single("res").combine(metrics) == 0.1


def test_parse_reads_four_comma_separated_weights():
    assert QualityWeights.parse("0.25, 0.25,0.5,0").as_tuple() == (0.25, 0.25, 0.5, 0.0)
    assert QualityWeights.parse("0.1,0.2,0.3,0.4").as_tuple() == (0.1, 0.2, 0.3, 0.4)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: QualityWeights(iso=0.5, eps=0.6), "sum to 1"),
        (lambda: QualityWeights(iso=-0.5, eps=1.5), "iso"),
        (lambda: QualityWeights(eps=float("nan")), "eps"),
        (lambda: QualityWeights(eps=True), "eps"),
        (lambda: QualityWeights.single("force"), "unknown metric"),
        (lambda: QualityWeights.parse("1,0,0"), "four"),
        (lambda: QualityWeights.parse("a,b,c,d"), "numbers"),
        (lambda: QualityWeights.parse("0.3,0.3,0.3,0"), "sum to 1"),
    ],
)
def test_bad_weights_raise_value_errors_naming_the_problem(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_weights_within_round_off_of_one_are_accepted():
    QualityWeights(iso=0.1, eps=0.2, vol=0.3, uni=0.4 + 5e-10)
    with pytest.raises(ValueError, match="sum to 1"):
        QualityWeights(iso=0.1, eps=0.2, vol=0.3, uni=0.4 + 5e-9)


def test_approximation_reward_follows_the_papers_equation():
    assert approximation_reward(0) == 0.0
    assert approximation_reward(1) == pytest.approx(math.exp(-0.1))
    assert approximation_reward(5, decay=0.3) == pytest.approx(math.exp(-1.5))
    values = [approximation_reward(n) for n in range(1, 10)]
    assert all(b < a for a, b in itertools.pairwise(values))


def test_contact_reward_follows_the_papers_equation():
    assert contact_reward(0) == 0.0
    assert contact_reward(3) == pytest.approx(1 - math.exp(-0.3))
    values = [contact_reward(n) for n in range(0, 10)]
    assert all(b > a for a, b in itertools.pairwise(values))
    assert all(0.0 <= v < 1.0 for v in values)


def test_collision_penalty_is_fixed_for_any_collision():
    assert collision_penalty(0) == 0.0
    assert collision_penalty(1) == collision_penalty(7) == COLLISION_PENALTY
    assert -1.0 < COLLISION_PENALTY < 0.0


@pytest.mark.parametrize("bad", [-1, 1.5, True])
def test_heuristics_reject_bad_counts(bad):
    for function in (approximation_reward, contact_reward, collision_penalty):
        with pytest.raises(ValueError, match="non-negative integer"):
            function(bad)


def test_heuristics_reject_bad_decay():
    with pytest.raises(ValueError, match="decay"):
        approximation_reward(1, decay=0.0)
    with pytest.raises(ValueError, match="decay"):
        contact_reward(1, decay=float("nan"))
