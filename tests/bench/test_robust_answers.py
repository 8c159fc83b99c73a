"""The transport tables of ``bench/robust_answers.py``, checked by hand and against scipy."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
from scipy import stats

import robust_answers
from robust_answers import AnswerLifts, Job, exact, other_engine_table, transport_table

BENCH_FILE = robust_answers.__file__


def answer(obj: str, check: str, lifts: int, carries: int, unreachable: int = 0) -> AnswerLifts:
    """A run whose best-y trial is its answer (5 fresh attempts)."""
    return AnswerLifts(obj, "graspbo", 0, lifts, lifts, 5, True, 1.0, weights="default",
                       check=check, best_carries=carries, answer_carries=carries,
                       answer_unreachable=unreachable)


def test_exact_is_the_clopper_pearson_interval() -> None:
    low, high = stats.beta.ppf([0.025, 0.975], [7, 8], [4, 3])  # 7 of 10: Beta(7, 4), (8, 3)
    assert exact(7, 10) == f"7/10 (70%, {low:.0%}-{high:.0%})"
    assert exact(0, 0) == "0/0"


def test_the_table_pools_objects_and_compares_the_checks() -> None:
    runs = [answer("chips_can", "lift", 5, 2), answer("ycb_mug", "lift", 4, 1, unreachable=3),
            answer("chips_can", "transport", 5, 5), answer("ycb_mug", "transport", 5, 4)]
    lines = transport_table(runs).splitlines()
    pooled = [line for line in lines if line.startswith("| all |")]
    assert [line.split(" | ")[3] for line in pooled] == ["lift", "transport"]
    cells = pooled[0].split(" | ")
    assert cells[4].startswith("9/10 (90%") and cells[5].startswith("3/10 (30%")
    assert cells[6] == "3" and cells[7].startswith("3/7 (43%")  # carried of the reachable
    assert any("transport rate with check transport minus lift: +0.60" in line
               for line in lines)


def test_the_other_engines_table_pools_only_the_runs_that_made_it() -> None:
    made = [dataclasses.replace(answer("chips_can", "transport", 5, 5), other_attempts=5,
                                other_lifts=4, other_carries=3),
            dataclasses.replace(answer("ycb_mug", "transport", 5, 5), other_attempts=5,
                                other_lifts=5, other_carries=1)]
    assert other_engine_table([answer("chips_can", "lift", 5, 5)]) == ""  # none made
    lines = other_engine_table([*made, answer("ycb_mug", "lift", 5, 5)]).splitlines()
    pooled = next(line for line in lines if line.startswith("| all | transport |"))
    assert f"| {exact(9, 10)} | {exact(4, 10)} |" in pooled
    assert not any(line.startswith("| all | lift |") for line in lines)


def test_job_names_differ_in_every_setting() -> None:
    job = Job("chips_can", "graspbo", 0, "", 5, 0, "default", "lift", "arm", None)
    others = [dataclasses.replace(job, seed=1), dataclasses.replace(job, check="transport"),
              dataclasses.replace(job, weights="0,1,0,0"),
              dataclasses.replace(job, strategy="robust"),
              dataclasses.replace(job, object="/x/duck.urdf")]
    assert len({job.name, *(o.name for o in others)}) == 1 + len(others)
    assert "/" not in dataclasses.replace(job, object="/x/duck.urdf").name


def test_tables_from_prints_a_stopped_benchs_runs(tmp_path) -> None:
    runs = tmp_path / "runs.json"
    runs.write_text(json.dumps([dataclasses.asdict(answer("ycb_mug", "transport", 5, 4))]))
    printed = subprocess.run([sys.executable, BENCH_FILE, "--tables-from", str(runs)],
                             capture_output=True, text=True, check=True).stdout
    assert "| ycb_mug | graspbo | default | transport | 5/5 (100%" in printed
    assert "4/5 (80%" in printed


@pytest.mark.parametrize("check", ["lift,carry", ""])
def test_an_unknown_check_is_refused(check: str) -> None:
    done = subprocess.run([sys.executable, BENCH_FILE, "--check", check, "--seeds", "0"],
                          capture_output=True, text=True)
    assert done.returncode == 2 and "--check takes a comma-separated subset" in done.stderr
