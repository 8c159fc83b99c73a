"""The end-of-run report of infeasible poses: counted by reason, and a warning when a gated arm
run spent most of its trials on poses out of the arm's reach."""

from __future__ import annotations

from graspbo.cli.optimize_progress import reach_warning
from graspbo.cli.run_summary import trials_text
from graspbo.optimize.summary import infeasible_counts
from graspbo.store import TrialRecord


def trial(index: int, failure: str | None) -> TrialRecord:
    return TrialRecord(index=index, phase="bo", x=(0.5, 0.5), y=0.0, failure=failure)


def test_infeasible_poses_are_counted_by_reason_most_frequent_first():
    failures = ["no_ik", None, "outside_capability_map", "object_lost", "no_ik",
                "outside_capability_map", "outside_capability_map", "workbench_collision"]
    counts = infeasible_counts([trial(i, f) for i, f in enumerate(failures)])
    # a physics failure (object_lost) is an executed grasp, not an infeasible pose
    assert counts == {"outside_capability_map": 3, "no_ik": 2, "workbench_collision": 1}
    assert list(counts) == ["outside_capability_map", "no_ik", "workbench_collision"]
    assert trials_text(8, counts) == ("8 (6 infeasible poses: outside_capability_map 3, "
                                      "no_ik 2, workbench_collision 1)")
    assert trials_text(8, {}) == "8"


def summary(mode: str, strategy: str, infeasible: dict[str, int]) -> dict:
    return {"mode": mode, "strategy": strategy, "n_trials": 70,
            "infeasible_trials": infeasible}


def test_the_reach_warning_needs_half_the_trials_unreachable_in_a_gated_arm_run():
    unreachable = {"outside_capability_map": 30, "no_ik": 5, "workbench_collision": 20}
    warning = reach_warning(summary("arm", "graspbo", unreachable))
    assert warning is not None and warning.startswith("35 of 70 trials")
    assert "--object-pose" in warning
    # one short of half; the table is not the arm's reach; the paper's search spends them
    assert reach_warning(summary("arm", "graspbo", {**unreachable, "no_ik": 4})) is None
    assert reach_warning(summary("free", "graspbo", unreachable)) is None
    assert reach_warning(summary("arm", "paper", unreachable)) is None
    assert reach_warning(summary("arm", "robust", unreachable)) is not None
