"""The run list and the comparison of runs in a real headless Chromium: settings columns and
filters, times, checks shown with their parents, three runs picked and drawn on one chart."""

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

#: The compare page's series: name and number of points.
SERIES = """() => echarts.getInstanceByDom(document.getElementById('comparison')).getOption()
    .series.map((s) => [s.name, s.data.length])"""

DRILLS = ("drill-arm", "drill-arm-2", "drill-arm-3")


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("varied") / "runs.db"
    write_varied_store(path)
    return path


def _column(tab: Any, key: str) -> list[str]:
    """The texts of one column of the run list."""
    return tab.evaluate(f"""() => {{
        const at = [...document.querySelectorAll('#runs thead tr:last-child th')]
            .findIndex((th) => th.dataset.key === '{key}');
        return [...document.querySelectorAll(`#runs tbody tr td:nth-child(${{at + 1}})`)]
            .map((cell) => cell.textContent.trim());
    }}""")


def test_the_list_shows_settings_times_states_and_filters_by_them(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    tab.goto(serve(create_app(store)).url + "/")
    tab.wait_for_function("() => document.body?.dataset.runs")
    assert _column(tab, "name") == ["mug-free", *DRILLS, "one-trial", "stopped"]
    assert _column(tab, "object") == ["mug", *["power_drill"] * 3, "mug", "mug"]
    assert _column(tab, "strategy") == ["", "paper", "paper", "paper", "", ""]
    assert _column(tab, "state")[-1].startswith("interrupted interrupted by Ctrl-C at ")
    assert all(re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", text)
               for text in _column(tab, "created"))
    tab.select_option("#filter-object", "power_drill")
    assert _column(tab, "name") == list(DRILLS)
    tab.select_option("#filter-mode", "free")
    assert _column(tab, "name") == []
    tab.select_option("#filter-object", "")
    assert _column(tab, "name") == ["mug-free", "one-trial", "stopped"]
    tab.wait_for_timeout(1200)  # a poll redraws the list: the choices hold
    assert _column(tab, "name") == ["mug-free", "one-trial", "stopped"]
    assert log.errors == []


def test_a_check_is_shown_with_its_run(
    made_store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    tab.goto(serve(create_app(made_store)).url + "/")
    tab.wait_for_function("() => document.body?.dataset.runs")
    names = _column(tab, "name")
    assert CHECKED_RUN in names and f"{CHECKED_RUN}/robustness" not in names
    answer = _column(tab, "check")[names.index(CHECKED_RUN)]
    assert re.fullmatch(r"#\d+: 4/5 lifts", answer)
    assert log.errors == []


def test_three_runs_picked_in_the_list_are_compared_on_one_chart(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    tab.goto(serve(create_app(store)).url + "/")
    tab.wait_for_function("() => document.body?.dataset.runs")
    assert tab.locator("#compare").is_disabled()
    for name in DRILLS:
        tab.get_by_label(f"select {name}", exact=True).check()
    tab.wait_for_timeout(1200)  # ticks survive the list's next poll
    assert tab.locator("#runs input:checked").count() == 3
    with tab.expect_download() as downloaded:
        tab.locator("#download-csv").click()
    lines = Path(downloaded.value.path()).read_text().splitlines()
    assert len(lines) == 1 + 8 + 10 + 6 and lines[0].startswith("run,index,")
    tab.locator("#compare").click()
    tab.wait_for_function("() => document.body?.dataset.compared === '3:run'")
    assert tab.evaluate(SERIES) == [["drill-arm", 8], ["drill-arm-2", 10], ["drill-arm-3", 6]]
    tab.select_option("#grouping", "object")
    tab.wait_for_function("() => document.body?.dataset.compared === '3:object'")
    assert tab.evaluate(SERIES) == [["power_drill", 8], ["power_drill", 10], ["power_drill", 6],
                                    ["power_drill (n=3)", 6], ["power_drill (n=3)", 6],
                                    ["power_drill (n=3)", 6]]
    assert "group=object" in tab.url
    assert tab.locator("#compared tbody tr").count() == 3
    assert log.errors == []
