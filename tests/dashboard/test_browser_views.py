"""The campaign page, the robustness check and trial pictures in a real headless Chromium.

Each test saves a full-page screenshot in its folder (``campaign.png``, ``robustness.png``,
``trial_picture.png``) for a person to look at.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fake_runs import write_sample_store
from made_runs import (
    CAMPAIGN,
    CHECKED_RUN,
    OBJECTS_CAMPAIGN,
    OTHER_SCRIPT,
    SCRIPT,
    SIM_RUN,
    write_checked_run,
)
from served import ConsoleLog, Served

from graspbo.dashboard import create_app

#: Series of each chart on the campaign page.
SERIES = """() => [...document.querySelectorAll('#panels .chart')].map((box) =>
    echarts.getInstanceByDom(box).getOption().series.length)"""


#: Per labelled header of the paper's table: its text, and whether it stands over the text of
#: its column's first row (their horizontal extents overlap).
HEADERS_OVER_CELLS = """() => {
    const extent = (node) => {
        const range = document.createRange();
        range.selectNodeContents(node);
        return range.getBoundingClientRect();
    };
    const table = document.querySelector('#paper-table table');
    const first = table.querySelector('tbody tr');
    return [...table.querySelectorAll('thead th')].filter((th) => th.textContent)
        .map((th) => {
            const head = extent(th), cell = extent(first.cells[th.cellIndex]);
            return [th.textContent, head.left < cell.right && cell.left < head.right];
        });
}"""


def _screenshot(tab: Any, path: Path) -> None:
    shot = tab.screenshot(full_page=True)
    assert shot[:8] == b"\x89PNG\r\n\x1a\n"
    path.write_bytes(shot)


def test_the_campaign_page_shows_its_table_claims_and_lines(
    made_store: Path, tmp_path: Path, serve: Callable[[Any], Served],
    page: tuple[Any, ConsoleLog],
) -> None:
    tab, log = page
    url = serve(create_app(made_store)).url
    tab.goto(url + "/")
    tab.wait_for_function("() => document.body?.dataset.runs")
    tab.get_by_role("link", name=CAMPAIGN.name, exact=True).click()
    tab.wait_for_function("() => document.body?.dataset.campaign === '16/16'")
    assert tab.locator("#table-title").inner_text().startswith("Table IV.")
    # mean and success rows, the paper's and the robust twins', and the two totals
    assert tab.locator("#paper-table tbody tr").count() == 6
    assert tab.locator("#paper-table tbody tr").first.locator("td .paper").count() == 4
    assert tab.locator("#claims li").count() == 2
    # four metrics of two runs each, paper's and robust: a mean line apiece, too few runs
    # for a band
    assert tab.evaluate(SERIES) == [8]
    names = tab.evaluate("""() => echarts.getInstanceByDom(document.querySelector(
        '#panels .chart')).getOption().series.map((series) => series.name)""")
    assert names == [f"w{i} = 1{robust} (n=2, too few runs for a band)"
                     for robust in ("", ", robust") for i in range(1, 5)]
    assert tab.get_by_role("link", name="the campaign's runs").get_attribute("href") == (
        f"./?campaign={CAMPAIGN.name}")
    assert tab.evaluate("""() => echarts.getInstanceByDom(document.querySelector(
        '#panels .chart')).getOption().xAxis[0].data""") == ["0", "1", "2"]
    facts = tab.locator("#facts").inner_text()
    assert re.search(r"created\s+\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", facts)
    assert tab.locator("#facts .state").inner_text() == "finished"
    _screenshot(tab, tmp_path / "campaign.png")
    tab.get_by_role("link", name="compared by cell").click()
    tab.wait_for_function("() => document.body?.dataset.compared === '16:cell'")
    lines = tab.evaluate("""() => echarts.getInstanceByDom(document.getElementById(
        'comparison')).getOption().series.map((series) => series.name)""")
    assert len(lines) == 16 + 8 and all(line.endswith("(n=2)") for line in lines[16:])
    assert log.errors == []


def test_table_ii_puts_each_object_over_its_own_column(
    made_store: Path, tmp_path: Path, serve: Callable[[Any], Served],
    page: tuple[Any, ConsoleLog],
) -> None:
    tab, log = page
    tab.goto(serve(create_app(made_store)).url + f"/campaign?name={OBJECTS_CAMPAIGN.name}")
    tab.wait_for_function("() => document.body?.dataset.campaign === '1/1'")
    assert tab.locator("#table-title").inner_text().startswith("Table II.")
    assert tab.evaluate(HEADERS_OVER_CELLS) == [["Pringles (chips can)", True]]
    _screenshot(tab, tmp_path / "table_ii.png")
    assert log.errors == []


def test_the_robustness_check_shows_candidates_lifts_and_the_answer(
    made_store: Path, tmp_path: Path, serve: Callable[[Any], Served],
    page: tuple[Any, ConsoleLog],
) -> None:
    tab, log = page
    tab.goto(serve(create_app(made_store)).url + f"/run?name={CHECKED_RUN}")
    tab.wait_for_function("() => document.body?.dataset.trials")
    rows = tab.locator("#robustness tbody tr")
    assert rows.count() == 3
    starts = [rows.nth(i).locator("td").nth(2).inner_text() for i in range(3)]
    assert starts == ["clear"] * 3  # no hand link in the object at the pose
    lifts = [rows.nth(i).locator("td").nth(3).inner_text() for i in range(3)]
    assert lifts == [f"{sum(s)} of 5" for s in SCRIPT]
    # 2, 4 and 0 of 5: Clopper-Pearson 95 % intervals, in whole percent
    rates = [rows.nth(i).locator("td").nth(4).inner_text() for i in range(3)]
    assert rates == ["5–85 %", "28–99 %", "0–52 %"]
    reached = [rows.nth(i).locator("td").nth(6).inner_text() for i in range(3)]
    assert reached == ["–"] * 3  # a robot's plain repeats: no placements to count at
    assert tab.locator("#robustness .attempt.lifted").count() == sum(map(sum, SCRIPT))
    assert tab.locator("#robustness tr.answer").count() == 1
    assert rows.nth(1).get_attribute("class") == "answer"
    assert "repeated execution" in tab.locator("#robustness-perturbation").inner_text()
    assert tab.locator("#robustness-summary").inner_text().startswith("Answer: trial #")
    _screenshot(tab, tmp_path / "robustness.png")
    assert log.errors == []


def test_a_check_made_in_both_engines_shows_their_lifts_side_by_side(
    tmp_path: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog],
) -> None:
    store = tmp_path / "runs.db"
    report = write_checked_run(store, "both", other=True)
    tab, log = page
    tab.goto(serve(create_app(store)).url + "/run?name=both")
    tab.wait_for_function("() => document.body?.dataset.trials")
    heads = tab.locator("#robustness thead th").all_inner_texts()
    assert heads[6:8] == ["in MuJoCo", "attempts in MuJoCo"]
    rows = tab.locator("#robustness tbody tr")
    there = [rows.nth(i).locator("td").nth(6).inner_text() for i in range(3)]
    assert there == [f"{sum(s)} of 5" for s in OTHER_SCRIPT]
    # the first candidate: 2 lifts here and 5 there, the most in both engines together
    assert report.answer is not None and report.answer.trial == report.candidates[0].trial
    assert rows.nth(0).get_attribute("class") == "answer"
    assert "as often in MuJoCo" in tab.locator("#robustness-perturbation").inner_text()
    assert "here and in MuJoCo" in tab.locator("#robustness-state").inner_text()
    _screenshot(tab, tmp_path / "robustness_both.png")
    tab.goto(serve(create_app(store)).url + "/")  # the list says both engines' lifts too
    tab.wait_for_function("() => document.body?.dataset.runs")
    row = tab.locator("#runs tbody tr", has_text="both")
    assert re.search(r"#\d+: 2/5 lifts, 5/5 in MuJoCo", row.inner_text())
    assert log.errors == []


def test_a_transport_checks_answer_is_carried_in_the_list_and_on_its_page(
    tmp_path: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog],
) -> None:
    store = tmp_path / "runs.db"
    report = write_checked_run(store, "carry", test="transport")
    assert report.answer is not None and report.answer.lifts == 4  # the script's second
    tab, log = page
    served = serve(create_app(store)).url
    tab.goto(served + "/")
    tab.wait_for_function("() => document.body?.dataset.runs")
    row = tab.locator("#runs tbody tr", has_text="carry")
    assert re.search(r"#\d+: 4/5 carried", row.inner_text())
    tab.goto(served + "/run?name=carry")
    tab.wait_for_function("() => document.body?.dataset.trials")
    assert "carried 4 of 5 (carry rate 28–99 % at 95 %)" in tab.locator(
        "#answer-line").inner_text()
    assert log.errors == []


def test_a_rows_picture_button_shows_the_trial_rendered(
    made_store: Path, tmp_path: Path, serve: Callable[[Any], Served],
    page: tuple[Any, ConsoleLog],
) -> None:
    tab, log = page
    application = create_app(made_store, picture_cache=tmp_path / "pictures")
    tab.goto(serve(application).url + f"/run?name={SIM_RUN}")
    tab.wait_for_function("() => document.body?.dataset.trials === '2'")
    tab.locator("#trials tbody tr").nth(1).get_by_role("button").click()
    tab.wait_for_function("""() => {
        const image = document.getElementById('trial-picture-image');
        return !image.hidden && image.naturalWidth === 960;
    }""", timeout=60_000)
    assert tab.locator("#trial-picture").is_visible()
    assert tab.locator("#trial-picture-title").inner_text() == "Trial #1"
    assert tab.locator("#trial-picture-status").inner_text().startswith("y ")
    _screenshot(tab, tmp_path / "trial_picture.png")
    tab.get_by_role("button", name="close").click()
    assert not tab.locator("#trial-picture").is_visible()
    assert len(list((tmp_path / "pictures").glob("*.png"))) == 1
    assert log.errors == []


def test_a_run_without_a_simulator_shows_no_picture_button(
    tmp_path: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    store = tmp_path / "runs.db"
    write_sample_store(store)
    tab, log = page
    tab.goto(serve(create_app(store, picture_cache=tmp_path / "pictures")).url
             + "/run?name=robot-study")
    tab.wait_for_function("() => document.body?.dataset.trials === '4'")
    assert tab.locator("#trials tbody tr").count() == 4
    assert tab.locator("#trials button.picture").count() == 0
    assert tab.locator("#no-pictures").inner_text().startswith(
        "No trial pictures: run 'robot-study' is a study run")
    assert log.errors == []
