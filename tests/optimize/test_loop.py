from dataclasses import asdict

import numpy as np
import pytest

from graspbo.optimize import GraspProblem, OptimizeConfig, RunConflictError, run_loop, summarize
from graspbo.optimize.config import settings_differences
from graspbo.optimize.plots import convergence_data
from graspbo.optimize.problem import make_optimizer
from graspbo.optimize.summary import first_trial_above
from graspbo.store import RunStore, TrialRecord


def _config(**changes):
    base = dict(object="analytic", mode="free", n_init=5, iterations=5, seed=3)
    return OptimizeConfig(**{**base, **changes})


def test_loop_stores_every_trial_before_telling(tmp_path, analytic_executor):
    config = _config()
    seen = []
    with RunStore(tmp_path / "runs.db") as store:
        problem = GraspProblem(config, executor=analytic_executor)

        def on_trial(trial, best, total):
            # the trial handed to the callback is already committed
            stored = store.trials("r")
            seen.append((trial.index, len(stored), best.y, total))

        result = run_loop(problem, store, "r", on_trial=on_trial)
        stored = store.trials("r")
        assert store.get_run("r").status == "finished"
    assert [t.index for t in stored] == list(range(10))
    assert [t.phase for t in stored] == ["init"] * 5 + ["bo"] * 5
    assert [(i, n) for i, n, _, _ in seen] == [(i, i + 1) for i in range(10)]
    assert all(total == 10 for *_, total in seen)
    best_so_far = np.maximum.accumulate([t.y for t in stored])
    np.testing.assert_allclose([b for _, _, b, _ in seen], best_so_far)
    assert result.best.y == pytest.approx(max(t.y for t in stored))
    assert analytic_executor.calls == 10


def _died_after(store, uninterrupted, config, stored):
    """A copy ``b`` of the run ``uninterrupted`` that died after ``stored`` trials."""
    store.create_run("b", {"kind": "optimize", **asdict(config)}, config.seed)
    for trial in uninterrupted.trials[:stored]:
        store.append_trial("b", TrialRecord(**{**trial.as_dict(), "x": tuple(trial.x)}))


@pytest.mark.parametrize(("hyperparameters", "executor_name", "stored"), [
    ("map", "analytic_executor", 6), ("mcmc", "analytic_executor", 6),
    ("mcmc", "analytic_executor", 8), ("mcmc", "gated_analytic_executor", 7),
])
def test_resume_repeats_the_uninterrupted_run(tmp_path, request, hyperparameters, executor_name,
                                              stored):
    """A run that died after some trials continues with the very trials the uninterrupted run
    made: the replay repeats the MCMC chains' path and the rejections of a gated search."""
    config = _config(hyperparameters=hyperparameters, iterations=7)
    executor = request.getfixturevalue(executor_name)
    with RunStore(tmp_path / "runs.db") as store:
        uninterrupted = run_loop(GraspProblem(config, executor=executor), store, "a")
        _died_after(store, uninterrupted, config, stored)
        calls_before = executor.calls
        progress = []
        resumed = run_loop(GraspProblem(config, executor=executor), store, "b", resume=True,
                           on_replay=lambda done, total: progress.append((done, total)))
    assert resumed.resumed_trials == resumed.replayed_trials == stored
    assert progress == [(i, stored) for i in range(stored + 1)]
    assert executor.calls - calls_before == 12 - stored
    assert [t.index for t in resumed.trials] == list(range(12))
    assert [t.x for t in resumed.trials] == [t.x for t in uninterrupted.trials]
    assert [t.y for t in resumed.trials] == [t.y for t in uninterrupted.trials]


def test_gated_resume_from_the_data_alone_would_differ(tmp_path, gated_analytic_executor):
    """What the replay is for: the same gated MCMC run rebuilt from its stored pairs alone (no
    asks) proposes other points, so the test above can fail."""
    config = _config(hyperparameters="mcmc", iterations=7)
    executor = gated_analytic_executor
    with RunStore(tmp_path / "runs.db") as store:
        uninterrupted = run_loop(GraspProblem(config, executor=executor), store, "a")
    problem = GraspProblem(config, executor=executor)
    optimizer = make_optimizer(config.search, problem.pose_space, problem)
    optimizer.tell(np.array([t.x for t in uninterrupted.trials[:7]]),
                   np.array([t.y for t in uninterrupted.trials[:7]]))
    assert not np.array_equal(optimizer.ask(), uninterrupted.trials[7].x)


def test_resume_of_a_run_made_otherwise_continues_from_its_data(tmp_path, analytic_executor):
    """A stored trial that this code would not have proposed (another version or machine) ends
    the replay there; the rest is told as stored and the run still completes its budget."""
    config = _config(hyperparameters="map")
    with RunStore(tmp_path / "runs.db") as store:
        uninterrupted = run_loop(GraspProblem(config, executor=analytic_executor), store, "a")
        store.create_run("b", {"kind": "optimize", **asdict(config)}, config.seed)
        for trial in uninterrupted.trials[:6]:
            x = tuple(trial.x)
            if trial.index == 3:
                x = (x[0] + 1e-3, *x[1:])
            store.append_trial("b", TrialRecord(**{**trial.as_dict(), "x": x}))
        progress = []
        resumed = run_loop(GraspProblem(config, executor=analytic_executor), store, "b",
                           resume=True,
                           on_replay=lambda done, total: progress.append((done, total)))
    assert resumed.resumed_trials == 6
    assert resumed.replayed_trials == 3
    assert progress == [(0, 6), (1, 6), (2, 6), (3, 6), (6, 6)]  # done once it parted
    assert [t.index for t in resumed.trials] == list(range(10))
    assert resumed.trials[3].x[0] == pytest.approx(uninterrupted.trials[3].x[0] + 1e-3)


def test_name_clash_and_config_clash_are_refused(tmp_path, analytic_executor):
    with RunStore(tmp_path / "runs.db") as store:
        run_loop(GraspProblem(_config(iterations=0), executor=analytic_executor), store, "r")
        with pytest.raises(RunConflictError, match="--resume"):
            run_loop(GraspProblem(_config(), executor=analytic_executor), store, "r")
        with pytest.raises(RunConflictError,
                           match=r"other settings: seed 3 \(now 4\); resume it") as refused:
            run_loop(GraspProblem(_config(seed=4), executor=analytic_executor), store, "r",
                     resume=True)
        assert "object" not in str(refused.value).split(";")[0]  # only what differs
        assert len(store.trials("r")) == 5


def test_settings_differences_name_each_differing_key_with_both_values():
    stored = {"seed": 7, "object": "mug", "weights": [0.0, 1.0], "mode": "arm"}
    given = {"mode": "arm", "object": "ycb_mug", "weights": [0.0, 1.0], "seed": 9,
             "space": "pose"}
    assert settings_differences(stored, given) == (
        'seed 7 (now 9), object "mug" (now "ycb_mug"), space null (now "pose")')
    assert settings_differences(given, dict(given)) == ""
    config = _config()
    assert config.problem_differences(_config(iterations=40, lift_best=False)) == ""
    assert config.problem_differences(_config(n_init=6)) == "n_init 5 (now 6)"


def test_summary_files_and_fields(tmp_path, analytic_executor):
    config = _config()
    with RunStore(tmp_path / "runs.db") as store:
        problem = GraspProblem(config, executor=analytic_executor)
        result = run_loop(problem, store, "r")
        summary = summarize(problem, result, tmp_path / "files", store_path=tmp_path / "runs.db")
    for key in ("best_y", "best_components", "best_pose", "lift_success", "n_trials",
                "first_trial_above_0_5", "wall_time_s", "files"):
        assert key in summary
    assert summary["n_trials"] == 10
    assert summary["best_y"] == pytest.approx(result.best.y)
    assert summary["lift_success"] is True
    for path in summary["files"].values():
        assert (tmp_path / "files" / path.split("/")[-1]).stat().st_size > 0
    # the model asks' optimizer time by phase: every trial's split, summed, within its total
    phases = summary["optimizer_phases_s"]
    assert set(phases) == {"hyperparameters", "surrogate", "global", "local"}
    for name, seconds in phases.items():
        by_trial = [t.timings.get(f"optimizer_{name}", 0.0) for t in result.trials]
        assert seconds == pytest.approx(sum(by_trial))
        assert all(v == 0.0 for v in by_trial[:5])  # the design's asks have no model phases
    for trial in result.trials:
        split = sum(v for k, v in trial.timings.items() if k.startswith("optimizer_"))
        assert split <= trial.timings["optimizer"]


def test_analytic_optimum_reached_with_force_closure(tmp_path, analytic_executor):
    with RunStore(tmp_path / "runs.db") as store:
        problem = GraspProblem(_config(n_init=8, iterations=12), executor=analytic_executor)
        result = run_loop(problem, store, "r")
    assert result.best.components["Q_f"] == 1.0
    assert result.best.y > 0.0


def test_first_trial_above_and_convergence_data():
    trials = [TrialRecord(index=i, phase="init", x=(0.0,), y=y)
              for i, y in enumerate([0.1, 0.5, 0.7, 0.2, 0.9])]
    assert first_trial_above(trials) == 2
    assert first_trial_above(trials, 0.95) is None
    data = convergence_data([t.y for t in trials], n_init=2)
    np.testing.assert_array_equal(data.trial, [0, 1, 2, 3, 4])
    np.testing.assert_allclose(data.best_so_far, [0.1, 0.5, 0.7, 0.7, 0.9])


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"n_init": 0}, "init"),
        ({"iterations": -1}, "iterations"),
        ({"weights": (0.5, 0.6, 0.0, 0.0)}, "sum"),
        ({"mode": "flying"}, "mode"),
        ({"objective": "best"}, "objective"),
        ({"stiffness": -1.0}, "stiffness"),
    ],
)
def test_config_rejects_bad_values(changes, message):
    with pytest.raises(ValueError, match=message):
        _config(**changes)


def test_config_round_trips_through_json():
    import json

    config = _config(weights=(0.25, 0.25, 0.25, 0.25), stiffness=0.4)
    assert OptimizeConfig.from_dict(json.loads(config.to_json())) == config


def test_default_weights_are_the_strategys():
    from graspbo.grasp import LIFT_WEIGHTS, QualityWeights

    assert OptimizeConfig().weights == LIFT_WEIGHTS.as_tuple()
    assert OptimizeConfig(strategy="robust").weights == LIFT_WEIGHTS.as_tuple()
    assert OptimizeConfig(strategy="paper").weights == QualityWeights().as_tuple()
    assert OptimizeConfig(strategy="paper", weights=(1.0, 0.0, 0.0, 0.0)).weights == (
        1.0, 0.0, 0.0, 0.0)
    # the learned weights are mostly uniformity and gravity support, and sum to 1
    assert LIFT_WEIGHTS.uni + LIFT_WEIGHTS.sup > 0.9
    stored = OptimizeConfig.from_dict({k: v for k, v in asdict(OptimizeConfig()).items()
                                       if k != "weights"})
    assert stored.weights == LIFT_WEIGHTS.as_tuple()
