"""The robustness check: distinct candidates (closing ones first) lifted again; the answer
lifts most."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from graspbo.objective.frames import pose_to_dict
from graspbo.optimize import GraspProblem, OptimizeConfig
from graspbo.optimize.robustness import candidates, check_robustness, lift_rate_interval
from graspbo.outcome import LiftResult
from graspbo.store import RunStore, TrialRecord


def _trial(index: int, x: list[float], y: float, closure: bool, problem,
           contacts: int | None = None) -> TrialRecord:
    pose = problem.decode(np.array(x))
    components = {"Q_f": 1.0 if closure else 0.0}
    if contacts is not None:
        components["n_c"] = contacts
    return TrialRecord(index=index, phase="bo", x=tuple(x), y=y, components=components,
                       pose=pose_to_dict(pose))


@pytest.fixture
def problem(analytic_executor):
    config = OptimizeConfig(object="analytic", mode="free", n_init=2, iterations=0)
    return GraspProblem(config, executor=analytic_executor)


def test_candidates_are_distinct_force_closure_trials_best_first(problem) -> None:
    trials = [
        _trial(0, [0.0, 0.0, 0.15, 0.0], 0.9, True, problem),
        _trial(1, [0.0, 0.0, 0.15, 0.001], 0.95, True, problem),  # the same grasp as trial 0
        _trial(2, [0.05, 0.0, 0.15, 1.0], 0.5, True, problem),
        _trial(3, [0.0, 0.05, 0.15, -1.0], 0.99, False, problem),  # no force closure
        _trial(4, [-0.05, 0.0, 0.15, 2.0], 0.3, True, problem),
    ]
    assert [t.index for t in candidates(problem, trials, 3)] == [1, 2, 4]
    assert [t.index for t in candidates(problem, trials, 1)] == [1]
    # A hand that starts inside the object comes after every collision-free grasp.
    colliding = TrialRecord(**{**trials[1].as_dict(), "x": trials[1].x,
                               "components": {"Q_f": 1.0, "n_j": 2}})
    assert [t.index for t in candidates(problem, [trials[0], colliding, trials[4]], 3)] == [
        0, 4]


def test_touching_trials_fill_the_candidates_after_every_closing_one(problem) -> None:
    trials = [
        _trial(0, [0.0, 0.0, 0.15, 0.0], 0.4, True, problem, contacts=9),
        _trial(1, [0.05, 0.0, 0.15, 1.0], 0.08, False, problem, contacts=15),
        _trial(2, [0.0, 0.05, 0.15, -1.0], 0.06, False, problem, contacts=11),
        _trial(3, [0.0, 0.05, 0.15, -1.001], 0.07, False, problem, contacts=12),  # as 2
        _trial(4, [-0.05, 0.0, 0.15, 2.0], 0.0, False, problem, contacts=0),  # touched nothing
        _trial(5, [-0.05, 0.05, 0.15, -2.0], 0.3, True, problem, contacts=8),
    ]
    assert [t.index for t in candidates(problem, trials, 2)] == [0, 5]
    assert [t.index for t in candidates(problem, trials, 5)] == [0, 5, 1, 3]
    assert [t.index for t in candidates(problem, trials[1:5], 5)] == [1, 3]


def test_a_touching_grasp_that_lifts_more_is_the_answer(tmp_path, problem,
                                                        analytic_executor) -> None:
    closing = _trial(0, [0.0, 0.0, 0.15, 0.0], 0.5, True, problem, contacts=9)
    wedged = _trial(1, [0.05, 0.0, 0.15, 1.0], 0.07, False, problem, contacts=14)
    holds = wedged.pose["position"]

    def lift(pose):
        held = np.allclose(pose.position, holds)
        return LiftResult(success=held, rise=0.1 if held else 0.0, slip=0.0,
                          reason=None if held else "dropped")

    analytic_executor.lift = lift
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        report = check_robustness(problem, store, "r", [closing, wedged], count=3, attempts=2)
    assert [c.trial for c in report.candidates] == [0, 1]
    assert report.answer is not None and report.answer.trial == 1
    assert [c.lifts for c in report.candidates] == [0, 2]


def test_candidates_at_either_end_of_the_roll_are_the_same_grasp(problem) -> None:
    # roll -pi and pi (the unit interval's ends) are one pose: distinct only by a full turn
    near_pi = 3.14159 - 0.01
    trials = [_trial(0, [0.0, 0.0, 0.15, near_pi], 0.9, True, problem),
              _trial(1, [0.0, 0.0, 0.15, -near_pi], 0.8, True, problem),
              _trial(2, [0.0, 0.0, 0.15, 0.0], 0.7, True, problem)]
    assert [t.index for t in candidates(problem, trials, 3)] == [0, 2]


@pytest.mark.parametrize("workers", [1, 2])
def test_the_answer_lifts_most_often_and_the_check_resumes(tmp_path, problem, analytic_executor,
                                                           workers) -> None:
    # workers=2 with a given executor (no config to rebuild it from) lifts here all the same
    trials = [_trial(0, [0.0, 0.0, 0.15, 0.0], 0.9, True, problem),
              _trial(1, [0.05, 0.0, 0.15, 1.0], 0.5, True, problem)]
    slippery = trials[0].pose["position"]

    def lift(pose):
        # The higher-scoring grasp slips; the other holds.
        held = not np.allclose(pose.position, slippery)
        return LiftResult(success=held, rise=0.1 if held else 0.0, slip=0.0,
                          reason=None if held else "dropped")

    analytic_executor.lift = lift
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        progress: list[tuple[int, int, int]] = []
        report = check_robustness(problem, store, "r", trials, count=2, attempts=3,
                                  on_attempt=lambda *args: progress.append(args),
                                  workers=workers)
        stored = store.trials("r/robustness")
        again = check_robustness(problem, store, "r", trials, count=2, attempts=3)
    assert [(c.trial, c.lifts, c.attempts) for c in report.candidates] == [(0, 0, 3), (1, 3, 3)]
    assert report.answer is not None and report.answer.trial == 1
    assert "lifts 3 of 3 (lift rate 29-100 % at 95 %)" in report.summary()
    assert report.as_dict()["candidates"][1]["lift_rate_interval"] == pytest.approx(
        [0.025 ** (1 / 3), 1.0])
    assert len(stored) == 6 and sum(t.y for t in stored) == 3
    assert again == report  # everything came from the store
    assert progress == [(done, 6, 1) for done in range(7)]


def test_a_check_needs_a_worker(tmp_path, problem) -> None:
    with RunStore(tmp_path / "runs.db") as store, pytest.raises(ValueError, match="workers"):
        check_robustness(problem, store, "r", [], count=1, attempts=1, workers=0)


@pytest.mark.slow
def test_lifts_in_worker_processes_are_the_ones_made_here(tmp_path) -> None:
    # the simulator's built-in mustard bottle, rebuilt from the config in each worker
    from graspbo.sim.executor import top_grasp_pose

    config = OptimizeConfig(object="mustard_bottle", mode="free", n_init=2, iterations=0,
                            seed=3)
    with GraspProblem(config) as problem:
        poses = [top_grasp_pose(problem.executor, gap=gap, offset=(dx, 0.0))
                 for gap, dx in ((0.01, 0.0), (0.02, 0.03))]
        space = problem.pose_space.space  # x only tells the two grasps apart here
        trials = [TrialRecord(index=i, phase="bo", x=tuple(x), y=0.5 - 0.1 * i,
                              components={"Q_f": 1.0}, pose=pose_to_dict(pose))
                  for i, (x, pose) in enumerate(zip((space.lower, space.upper), poses,
                                                    strict=True))]
        stored = []
        for workers, path in ((1, "here.db"), (2, "workers.db")):
            with RunStore(tmp_path / path) as store:
                store.create_run("r", {"kind": "optimize"}, 0)
                report = check_robustness(problem, store, "r", trials, count=2, attempts=2,
                                          workers=workers)
                stored.append([(t.index, t.y, t.components, t.pose)
                               for t in store.trials("r/robustness")])
    assert len(stored[0]) == 4 and stored[0] == stored[1]
    assert report.answer is not None


def test_nothing_touched_means_no_answer(tmp_path, problem) -> None:
    trials = [_trial(0, [0.0, 0.0, 0.15, 0.0], 0.0, False, problem, contacts=0)]
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        progress: list[tuple[int, int, int]] = []
        report = check_robustness(problem, store, "r", trials, count=3, attempts=5,
                                  on_attempt=lambda *args: progress.append(args))
    assert report.answer is None and report.candidates == ()
    assert progress == [(0, 0, 1)]  # the bar says there is nothing to lift
    assert report.summary() == "no grasp touched the object"


def test_pose_noise_maps_the_placement_error_into_the_unit_cube(problem) -> None:
    from graspbo.optimize.problem import pose_noise

    space = problem.pose_space.space
    width = space.upper - space.lower
    sd = pose_noise(problem.pose_space, 0.005, 0.0)
    assert sd == pytest.approx((0.005 / width[0], 0.005 / width[1], 0.0, 0.0))
    turned = pose_noise(problem.pose_space, 0.005, 0.05)
    assert turned[0] > sd[0] and turned[2] == 0.0
    assert turned[3] == pytest.approx(0.05 / width[3])


def test_the_robust_strategy_names_its_unscented_incumbent(tmp_path, analytic_executor) -> None:
    from graspbo.optimize import run_loop

    config = OptimizeConfig(object="analytic", mode="free", n_init=6, iterations=4, seed=1,
                            strategy="robust", lift_best=False)
    with RunStore(tmp_path / "runs.db") as store:
        result = run_loop(GraspProblem(config, executor=analytic_executor), store, "r")
    assert result.robust_trial is not None
    assert result.robust_trial in {t.index for t in result.trials}


@pytest.mark.parametrize("attempts", [1, 3, 5, 10])
def test_lift_rate_intervals_are_exact_binomial_ones(attempts: int) -> None:
    # All lifts: the lower end p solves p^n = 0.025; no lift: the upper end 1 - 0.025^(1/n).
    assert lift_rate_interval(attempts, attempts) == pytest.approx((0.025 ** (1 / attempts), 1.0))
    assert lift_rate_interval(0, attempts) == pytest.approx((0.0, 1 - 0.025 ** (1 / attempts)))
    for lifts in range(1, attempts):
        low, high = lift_rate_interval(lifts, attempts)
        # Clopper-Pearson: P(X >= k | low) = 0.025 and P(X <= k | high) = 0.025.
        assert stats.binom.sf(lifts - 1, attempts, low) == pytest.approx(0.025, rel=1e-6)
        assert stats.binom.cdf(lifts, attempts, high) == pytest.approx(0.025, rel=1e-6)
        assert low < lifts / attempts < high


class _World:
    """A perturbed world whose lifts hold except for the poses at ``slippery`` positions."""

    def __init__(self, slippery: list) -> None:
        self.slippery = slippery
        self.lifted: list[int] = []

    def lift(self, pose, *, attempt: int = 0) -> LiftResult:
        self.lifted.append(attempt)
        held = not any(np.allclose(pose.position, where) for where in self.slippery)
        return LiftResult(success=held, rise=0.1 if held else 0.0, slip=0.0,
                          reason=None if held else "dropped")

    def transport(self, pose, *, attempt: int = 0):
        from graspbo.outcome import TransportResult

        lift = self.lift(pose, attempt=attempt)
        return TransportResult(lift.success, 0.0, 0.0, lift.reason, lift)


def _two_grasps(problem):
    return [_trial(0, [0.0, 0.0, 0.15, 0.0], 0.9, True, problem),
            _trial(1, [0.05, 0.0, 0.15, 1.0], 0.5, True, problem)]


class _EdgeWorld(_World):
    """A perturbed world whose lifts all hold, and whose feasibility check rejects the poses
    at ``edge`` positions at 9 of every 40 placements."""

    def __init__(self, edge: list) -> None:
        super().__init__([])
        self.edge = edge
        self.counted: list[list[int]] = []

    def reachable(self, pose, attempts) -> int:
        placements = list(attempts)
        self.counted.append(placements)
        at_edge = any(np.allclose(pose.position, where) for where in self.edge)
        return len(placements) - 9 * len(placements) // 40 if at_edge else len(placements)


def test_among_grasps_lifted_as_often_the_answer_is_reached_at_more_placements(
        tmp_path, problem, monkeypatch) -> None:
    from graspbo.optimize import robustness
    from graspbo.optimize.answer import stored_check

    trials = _two_grasps(problem)
    world = _EdgeWorld([trials[0].pose["position"]])  # the higher y is at the edge
    monkeypatch.setattr(robustness, "perturbed_world", lambda problem: (world, "test world"))
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        report = check_robustness(problem, store, "r", trials, count=2, attempts=3)
        rebuilt = stored_check(store, "r")
        again = check_robustness(problem, store, "r", trials, count=2, attempts=3)
        config = store.get_run("r/robustness").config
    draws = robustness.REACH_DRAWS
    assert [(c.trial, c.lifts, c.reached, c.reach_draws) for c in report.candidates] == [
        (0, 3, draws - 9 * draws // 40, draws), (1, 3, draws, draws)]
    assert report.answer is not None and report.answer.trial == 1  # not the best y
    assert f"reached at {draws - 9 * draws // 40} of {draws} other placements" in (
        report.candidates[0].text())
    assert "reached at" not in report.candidates[1].text()  # reached everywhere: nothing to say
    assert config["reach"] == {"0": draws - 9 * draws // 40, "1": draws}
    assert rebuilt == report and again == report  # the store keeps the counts
    assert len(world.counted) == 2  # counted once, by the first check
    placements = set(world.counted[0])
    assert len(placements) == draws and not placements & set(world.lifted)
    # the table says it too: of the answer at the edge, and in the candidates' order
    from dataclasses import replace

    from graspbo.cli.run_summary import _candidate_order, answer_text
    from graspbo.optimize.answer import RunAnswer

    at_edge = RunAnswer.of(trials, replace(report, answer=report.candidates[0]))
    assert answer_text(at_edge.as_dict()).endswith(
        f"; reached at {draws - 9 * draws // 40} of {draws} other placements")
    rows = sorted(report.as_dict()["candidates"], key=_candidate_order)
    assert [row["trial"] for row in rows] == [1, 0]


def test_the_answer_holds_in_both_engines_and_is_rebuilt_from_the_store(
        tmp_path, problem, analytic_executor) -> None:
    from graspbo.optimize.answer import run_answer, stored_check
    from graspbo.optimize.other_engine import OtherEngine

    trials = _two_grasps(problem)
    analytic_executor.lift = _World([]).lift  # both hold in the run's engine
    elsewhere = _World([trials[0].pose["position"]])  # the higher y slips in the other
    other = OtherEngine("mujoco", "free hand, perturbed world", elsewhere)
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        progress: list[tuple[int, int, int]] = []
        report = check_robustness(problem, store, "r", trials, count=2, attempts=3, other=other,
                                  on_attempt=lambda *args: progress.append(args))
        stored = store.trials("r/robustness")
        rebuilt = stored_check(store, "r")
        again = check_robustness(problem, store, "r", trials, count=2, attempts=3, other=other)
        answer = run_answer(store, "r")
    assert [(c.trial, c.lifts, c.other_lifts) for c in report.candidates] == [(0, 3, 0), (1, 3, 3)]
    assert report.answer is not None and report.answer.trial == 1  # not the best y: 6 lifts
    assert report.other_engine == "mujoco" and report.a_candidate_always_lifts
    assert "; 3 of 3 in MuJoCo (free hand, perturbed world)" in report.summary()
    assert elsewhere.lifted == [1, 2, 3, 1, 2, 3]  # the check's attempt numbers, once each
    assert len(stored) == 12 and sum(t.components.get("engine") == "mujoco" for t in stored) == 6
    assert progress == [(done, 12, 2) for done in range(13)]
    assert rebuilt == report and again == report  # the store says what the check said
    assert answer.trial.index == 1 and answer.as_dict()["other_lifts"] == 3
    assert answer.headline().endswith("; 3 of 3 in MuJoCo")


def test_a_grasp_that_starts_clear_of_the_object_is_the_answer_before_one_inside_it(
        tmp_path, problem, analytic_executor) -> None:
    from graspbo.cli.run_summary import answer_text
    from graspbo.optimize.answer import run_answer, stored_check

    clear, inside = _two_grasps(problem)[1], _two_grasps(problem)[0]
    inside = TrialRecord(**{**inside.as_dict(), "x": inside.x,
                            "components": {"Q_f": 1.0, "n_j": 2}})
    # the grasp that starts with two links in the object lifts every time, the clear one once
    lifts = iter([False, True, False])
    analytic_executor.lift = lambda pose: LiftResult(
        success=(held := np.allclose(pose.position, inside.pose["position"]) or next(lifts)),
        rise=0.1 if held else 0.0, slip=0.0, reason=None if held else "dropped")
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in (inside, clear):
            store.append_trial("r", trial)
        report = check_robustness(problem, store, "r", [inside, clear], count=2, attempts=3)
        rebuilt = stored_check(store, "r")
        answer = run_answer(store, "r")
        alone = check_robustness(problem, store, "r", [inside], count=1, attempts=3,
                                 finish=False)
    assert [(c.trial, c.lifts, c.clear) for c in report.candidates] == [(1, 1, True),
                                                                       (0, 3, False)]
    assert report.answer is not None and report.answer.trial == 1
    assert rebuilt == report and answer.trial.index == 1
    assert report.as_dict()["candidates"][1]["colliding_links"] == 2
    assert "colliding_links" not in report.as_dict()["candidates"][0]
    assert "starts with" not in answer_text(answer.as_dict())
    # with no clear candidate the answer starts inside the object, and says so
    assert alone.answer is not None and alone.answer.trial == 0
    assert alone.summary().startswith("trial #0 lifts 3 of 3 (lift rate 29-100 % at 95 %) under")
    assert alone.summary().endswith("; starts with 2 hand links in the object")


def test_the_run_engines_lifts_break_a_tie_in_both(tmp_path, problem, analytic_executor) -> None:
    from graspbo.optimize.other_engine import OtherEngine

    trials = _two_grasps(problem)
    # trial 0 holds here and slips there; trial 1 the other way round: 3 lifts each
    analytic_executor.lift = _World([trials[1].pose["position"]]).lift
    other = OtherEngine("mujoco", "perturbed world", _World([trials[0].pose["position"]]))
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        report = check_robustness(problem, store, "r", trials, count=2, attempts=3, other=other)
    assert report.answer is not None and report.answer.trial == 0
    assert [c.rank for c in report.candidates] == [(True, 3, 3, 3, 0, 0.9), (True, 3, 0, 0, 0, 0.5)]


def test_a_check_lifts_in_its_own_engine_only_when_the_other_cannot(
        tmp_path, problem, analytic_executor) -> None:
    from graspbo.optimize.answer import stored_check
    from graspbo.optimize.other_engine import OtherEngine

    trials = _two_grasps(problem)
    analytic_executor.lift = _World([trials[0].pose["position"]]).lift
    missing = OtherEngine("mujoco", "perturbed world", None, reason="no such mesh")
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        report = check_robustness(problem, store, "r", trials, count=2, attempts=2,
                                  other=missing)
        assert stored_check(store, "r") == report
    assert report.other_engine is None and report.other_reason == "no such mesh"
    assert report.answer is not None and report.answer.trial == 1
    assert report.summary().endswith("not lifted in the other engine: no such mesh")


def test_a_transport_check_carries_in_the_other_engine_too(tmp_path, problem,
                                                           analytic_executor) -> None:
    from graspbo.optimize.answer import stored_check
    from graspbo.optimize.other_engine import OtherEngine
    from graspbo.outcome import TransportResult

    trials = _two_grasps(problem)
    analytic_executor.transport = lambda pose: TransportResult(
        True, 0.0, 0.0, None, LiftResult(True, 0.1, 0.0))  # both carried in the run's engine
    elsewhere = _World([trials[0].pose["position"]])  # the higher y drops in the other
    with RunStore(tmp_path / "carry.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        carried = check_robustness(problem, store, "r", trials, count=2, attempts=2,
                                   test="transport",
                                   other=OtherEngine("mujoco", "perturbed world", elsewhere))
        rebuilt = stored_check(store, "r")
    assert carried.other_engine == "mujoco" and carried.other_reason is None
    assert [(c.trial, c.lifts, c.other_lifts, c.held) for c in carried.candidates] == [
        (0, 2, 0, 2), (1, 2, 2, 2)]
    assert carried.answer is not None and carried.answer.trial == 1
    assert elsewhere.lifted == [1, 2, 1, 2]  # each carry made its lift first
    assert rebuilt == carried


def test_among_grasps_never_carried_the_answer_is_the_one_whose_lift_held(
        tmp_path, problem, analytic_executor) -> None:
    from graspbo.optimize.answer import stored_check
    from graspbo.outcome import TransportResult

    trials = _two_grasps(problem)
    dropping = trials[0].pose["position"]  # the higher y drops in every lift

    def transport(pose):
        held = not np.allclose(pose.position, dropping)
        lift = LiftResult(success=held, rise=0.1 if held else 0.0, slip=0.0,
                          reason=None if held else "dropped")
        return TransportResult(False, 0.05 if held else 0.0, 0.0,
                               "slipped" if held else "dropped", lift)

    analytic_executor.transport = transport
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        report = check_robustness(problem, store, "r", trials, count=2, attempts=3,
                                  test="transport")
        rebuilt = stored_check(store, "r")
    assert [(c.trial, c.lifts, c.held) for c in report.candidates] == [(0, 0, 0), (1, 0, 3)]
    assert report.answer is not None and report.answer.trial == 1  # carried as often, held
    assert "carried 0 of 3 (carry rate 0-71 % at 95 %), its lift held in 3" in report.summary()
    assert report.as_dict()["answer"]["held"] == 3
    assert rebuilt == report


def test_a_check_begun_in_its_own_engine_ends_there(tmp_path, problem, analytic_executor) -> None:
    from graspbo.optimize.answer import stored_check
    from graspbo.optimize.other_engine import OtherEngine

    trials = _two_grasps(problem)
    analytic_executor.lift = _World([]).lift
    elsewhere = _World([trials[0].pose["position"]])
    with RunStore(tmp_path / "runs.db") as store:
        store.create_run("r", {"kind": "optimize"}, 0)
        for trial in trials:
            store.append_trial("r", trial)
        check_robustness(problem, store, "r", trials, count=2, attempts=2, finish=False)
        resumed = check_robustness(problem, store, "r", trials, count=2, attempts=2,
                                   other=OtherEngine("mujoco", "perturbed world", elsewhere))
        assert stored_check(store, "r") == resumed
    assert elsewhere.lifted == [] and resumed.other_engine is None
    assert resumed.answer is not None and resumed.answer.trial == 0  # by y, as begun
