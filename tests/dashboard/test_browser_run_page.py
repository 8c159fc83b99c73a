"""A run's page in a real headless Chromium: the answer first, infeasible poses apart, picture
buttons only where a picture can exist, the coverage plot's axes and colours, the run's state,
its campaign, and the parameter-importance view."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fake_runs import write_varied_store
from made_runs import CHECKED_RUN
from served import ConsoleLog, Served

from graspbo.dashboard import create_app
from graspbo.optimize.answer import run_answer
from graspbo.store import ReadOnlyRunStore

#: A time as the pages show it.
SHOWN_TIME = re.compile(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC")


def _option(tab: Any, box: str) -> Any:
    return tab.evaluate(f"() => echarts.getInstanceByDom(document.getElementById('{box}'))"
                        ".getOption()")


def _open(tab: Any, url: str, trials: int) -> None:
    tab.goto(url)
    tab.wait_for_function(f"() => document.body?.dataset.trials === '{trials}'")


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("varied") / "runs.db"
    write_varied_store(path)
    return path


def test_the_answer_leads_the_page_and_is_marked_on_the_chart(
    made_store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    with ReadOnlyRunStore(made_store) as reader:
        answer = run_answer(reader, CHECKED_RUN)
    assert answer.source == "robustness_check" and answer.trial != answer.best
    tab, log = page
    _open(tab, serve(create_app(made_store)).url + f"/run?name={CHECKED_RUN}", 12)
    line = tab.locator("#answer-line").inner_text()
    assert line == (f"trial #{answer.trial.index} ({answer.trial.phase}), "
                    f"y {answer.trial.y:.4f}, lifts 4 of 5 (lift rate 28–99 % at 95 %)")
    assert tab.locator("#answer-source").inner_text() == "(chosen by the robustness check)"
    pose = tab.locator("#answer-pose").inner_text()
    position = ", ".join(f"{v:.4f}" for v in answer.trial.pose["position"])
    assert f"({position})" in pose and "quaternion (x, y, z, w)" in pose
    assert re.search(r"parameters\s+x -?0\.\d{4}, y -?0\.\d{4}, z 0\.\d{4}, roll", pose)
    assert tab.locator("#answer-best").inner_text() == (
        f"best y {answer.best.y:.4f} (trial #{answer.best.index}), lifted 2 of 5 in the check")
    assert tab.locator("#answer-cross").inner_text() == (
        "Cross-check: lifts 4 of 5 in MuJoCo (free hand, perturbed world): lift rate 28-99 % "
        "at 95 %; dropped 1.")
    series = _option(tab, "convergence")["series"]
    assert series[3]["name"] == "answer (checked)"
    assert series[3]["data"] == [[answer.trial.index, answer.trial.y]]
    assert log.errors == []


def test_infeasible_poses_are_apart_and_have_no_picture_button(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    _open(tab, serve(create_app(store)).url + "/run?name=mug-free", 12)
    series = _option(tab, "convergence")["series"]
    assert [s["name"] for s in series] == ["executed grasp", "infeasible pose", "best so far",
                                           "answer (best y)"]
    assert [point[0] for point in series[1]["data"]] == [1, 5]  # the no_contact #9: executed
    assert len(series[0]["data"]) == 10 and series[1]["symbol"] != series[0].get("symbol")
    rows = tab.locator("#trials tbody tr")
    buttons = [rows.nth(i).locator("button.picture").count() for i in range(12)]
    assert buttons == [0 if i in (1, 5) else 1 for i in range(12)]
    assert tab.locator("#no-pictures").is_hidden()
    axes = [axis["name"] for axis in _option(tab, "coverage")["parallelAxis"]]
    assert axes == ["x", "y", "z", "roll", "objective y"]
    facts = tab.locator("#facts").inner_text()
    assert len(SHOWN_TIME.findall(facts)) == 2 and "+00:00" not in facts
    assert log.errors == []


def test_the_colour_bar_of_one_trial_stays_in_0_1(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    _open(tab, serve(create_app(store)).url + "/run?name=one-trial", 1)
    (scale,) = _option(tab, "coverage")["visualMap"]
    (y,) = _option(tab, "coverage")["series"][0]["data"][0][-1:]
    assert 0.0 <= scale["min"] < y < scale["max"] <= 1.0
    assert log.errors == []


def test_an_interrupted_run_shows_no_live_badge_and_a_campaigns_run_its_campaign(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    url = serve(create_app(store)).url
    _open(tab, url + "/run?name=stopped", 3)
    badge = tab.locator("#facts .state")
    assert badge.inner_text() == "interrupted"
    assert badge.get_attribute("title").startswith("interrupted by Ctrl-C at ")
    assert tab.locator(".state.running").count() == 0
    assert tab.locator("#facts").get_by_role("link").count() == 0
    _open(tab, url + "/run?name=camp/mug/eps/r00", 6)
    link = tab.locator("#facts").get_by_role("link", name="camp", exact=True)
    assert link.get_attribute("href") == "campaign?name=camp"
    assert log.errors == []


def test_the_importance_view_shows_each_parameters_share_and_slices(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    _open(tab, serve(create_app(store)).url + "/run?name=mug-free", 12)
    tab.wait_for_function("() => document.body?.dataset.importance === '12'", timeout=10_000)
    assert tab.locator("#importance-section").is_visible()
    bars = _option(tab, "importance")["series"][0]["data"]
    assert [bar["name"] for bar in bars] == ["x", "y", "z", "roll", "interactions"]
    assert all(0.0 <= bar["value"] <= 1.0 for bar in bars)
    assert sum(bar["value"] for bar in bars) == pytest.approx(1.0, abs=0.05)
    assert "GP of 12 trials" in tab.locator("#importance-note").inner_text()
    slices = tab.evaluate("""() => [...document.querySelectorAll('#slices .chart')].map((box) => {
        const option = echarts.getInstanceByDom(box).getOption();
        return [option.title[0].text, option.series.map((s) => s.data.length)];
    })""")
    assert slices == [[name, [10, 2]] for name in ("x", "y", "z", "roll")]
    assert log.errors == []
