"""The dashboard in a real headless Chromium: no console error, live updates, sorting."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fake_runs import write_run, write_sample_store
from served import ConsoleLog, Served

from graspbo.dashboard import create_app
from graspbo.store import RunStore
from graspbo.store.run_files import files_dir

WRITER = Path(__file__).with_name("store_writer.py")

#: A picture of a grasp, shown as a run's best.
PICTURE = Path(__file__).resolve().parents[2] / "docs" / "images" / "optimize_best_grasp.png"

#: What the run page's charts hold: the points of the convergence scatters (executed grasps
#: and infeasible poses), the lines of the parallel-coordinates plot.
CHART_SIZES = """() => {
    const series = echarts.getInstanceByDom(document.getElementById('convergence'))
        .getOption().series;
    return [series[0].data.length + series[1].data.length,
            echarts.getInstanceByDom(document.getElementById('coverage')).getOption()
                .series[0].data.length];
}"""


class Writer:
    """A ``store_writer.py`` process appending trials to a run on command."""

    def __init__(self, store: Path, run: str) -> None:
        self.process = subprocess.Popen(
            [sys.executable, str(WRITER), str(store), run], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, text=True)

    def command(self, line: str) -> None:
        """Send ``line`` and wait until the process has committed it."""
        assert self.process.stdin is not None and self.process.stdout is not None
        self.process.stdin.write(line + "\n")
        self.process.stdin.flush()
        assert self.process.stdout.readline().strip() == "ok"

    def close(self) -> None:
        """End the process."""
        assert self.process.stdin is not None
        self.process.stdin.close()
        assert self.process.wait(timeout=60) == 0


@pytest.fixture
def store(tmp_path: Path) -> Path:
    path = tmp_path / "runs.db"
    write_sample_store(path)
    return path


@pytest.fixture
def writer(store: Path) -> Iterator[Callable[[str], Writer]]:
    started: list[Writer] = []

    def start(run: str) -> Writer:
        started.append(Writer(store, run))
        return started[-1]

    yield start
    for process in started:
        process.close()


def _open(page: Any, url: str) -> None:
    page.goto(url)
    page.wait_for_function("() => document.body?.dataset.trials || document.body?.dataset.runs")


def _wait_until(page: Any, condition: str, arg: Any = None, timeout: float = 2.0) -> float:
    """Seconds until the JavaScript ``condition(arg)`` held (fails after ``timeout``)."""
    start = time.monotonic()
    page.wait_for_function(condition, arg=arg, timeout=timeout * 1000)
    return time.monotonic() - start


def test_pages_load_without_console_errors(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    folder = files_dir(store, "mug-free")
    folder.mkdir(parents=True)
    (folder / "best_grasp.png").write_bytes(
        PICTURE.read_bytes())
    url = serve(create_app(store)).url
    _open(tab, url + "/")
    assert tab.locator("#runs tbody tr").count() == 1
    assert tab.locator("#studies tbody tr").count() == 1
    assert tab.locator("#campaigns tbody tr").count() == 1
    assert tab.get_by_role("link", name="camp", exact=True).get_attribute("href") == (
        "campaign?name=camp")
    tab.locator("#campaigns").get_by_role("link", name="runs", exact=True).click()
    tab.wait_for_function("() => document.querySelectorAll('#runs tbody tr').length === 2")
    tab.get_by_role("link", name="camp/mug/eps/r00", exact=True).click()
    tab.wait_for_function("() => document.body?.dataset.trials === '6'")
    _open(tab, url + "/run?name=mug-free")
    assert tab.evaluate(CHART_SIZES) == [12, 12]
    tab.wait_for_function("() => document.getElementById('picture').naturalWidth > 0")
    assert tab.locator("#facts .state").inner_text() == "finished"
    assert log.errors == []


def test_a_run_written_by_another_process_shows_up_and_grows_without_reload(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog],
    writer: Callable[[str], Writer],
) -> None:
    tab, log = page
    url = serve(create_app(store)).url
    _open(tab, url + "/")
    live = writer("live-run")
    live.command("append 2")
    assert _wait_until(tab, "() => [...document.querySelectorAll('#runs a')]"
                            ".some((a) => a.textContent === 'live-run')") < 2.0
    tab.get_by_role("link", name="live-run", exact=True).click()
    tab.wait_for_function("() => document.body?.dataset.trials === '2'")
    tab.evaluate("() => { window.notReloaded = true; }")
    for expected in (3, 7):
        live.command(f"append {expected - int(tab.evaluate('document.body.dataset.trials'))}")
        seconds = _wait_until(tab, f"() => ({CHART_SIZES})()[0] === {expected}")
        assert seconds < 2.0
        assert tab.evaluate(CHART_SIZES) == [expected, expected]
        assert tab.locator("#trials tbody tr").count() == expected
    live.command("finish")
    _wait_until(tab, "() => document.querySelector('#facts .state').textContent === 'finished'",
                timeout=6.0)
    assert tab.evaluate("window.notReloaded") is True
    assert log.errors == []


def _column(tab: Any, key: str) -> list[str]:
    """The texts of a column of the trial table (without the rows' picture buttons)."""
    return tab.evaluate(f"""() => {{
        const at = [...document.querySelectorAll('#trials thead tr:last-child th')]
            .findIndex((th) => th.dataset.key === '{key}');
        return [...document.querySelectorAll(`#trials tbody tr td:nth-child(${{at + 1}})`)]
            .map((cell) => {{
                const copy = cell.cloneNode(true);
                copy.querySelectorAll('button').forEach((button) => button.remove());
                return copy.textContent.trim();
            }});
    }}""")


def test_trial_table_sorts_and_filters(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    tab, log = page
    _open(tab, serve(create_app(store)).url + "/run?name=mug-free")
    assert _column(tab, "index") == [str(i) for i in range(12)]
    in_index_order = [float(v) for v in _column(tab, "y")]
    header = tab.locator("#trials th[data-key='y']")
    header.click()
    ys = [float(v) for v in _column(tab, "y")]
    assert ys == sorted(in_index_order, reverse=True) != in_index_order
    assert header.get_attribute("aria-sort") == "descending"
    tab.locator("#trials th[data-key='y']").click()
    assert [float(v) for v in _column(tab, "y")] == sorted(ys)
    tab.locator("#trials th[data-key='failure']").click()
    failures = _column(tab, "failure")
    assert failures[:3] == sorted(failures[:3], reverse=True) and failures[-1] == ""
    tab.fill("#trials-filter", "outside_capability")
    assert _column(tab, "failure") == ["outside_capability_map"]
    tab.fill("#trials-filter", "")
    tab.select_option("#trials-outcome", "failed")
    assert len(_column(tab, "failure")) == 3
    tab.select_option("#trials-outcome", "ok")
    assert set(_column(tab, "failure")) == {""}
    assert log.errors == []


def test_service_dashboard_asks_for_the_token(
    store: Path, serve: Callable[[Any], Served], page: tuple[Any, ConsoleLog]
) -> None:
    from graspbo.dashboard import mount, public_paths
    from graspbo.service import StudyService
    from graspbo.service.app import create_app as create_service

    token = "s" * 32
    application = create_service(StudyService(store), token=token,
                                 open_paths=public_paths("/dashboard"))
    mount(application, store, "/dashboard")
    url = serve(application).url
    tab, log = page
    tab.goto(url + "/dashboard/")
    tab.locator("#token-form input").fill(token)
    tab.locator("#token-form button").click()
    tab.wait_for_function("() => document.body?.dataset.runs === '5'", timeout=5000)
    _open(tab, url + "/dashboard/run?name=mug-free")
    assert tab.evaluate(CHART_SIZES) == [12, 12]
    # The refused first fetch is the one console error, logged by the browser itself.
    assert all("401" in error for error in log.errors)


def test_screenshot_of_a_run_page(tmp_path: Path, serve: Callable[[Any], Served],
                                  page: tuple[Any, ConsoleLog]) -> None:
    """A 60-trial run with its picture, saved as ``dashboard.png`` in the test's folder (the
    README's is made from a real run by ``scripts/dashboard_screenshot.py``)."""
    store = tmp_path / "runs.db"
    with RunStore(store) as writing:
        write_run(writing, "mug-free-s3", 60, n_init=10)
    folder = files_dir(store, "mug-free-s3")
    folder.mkdir(parents=True)
    (folder / "best_grasp.png").write_bytes(PICTURE.read_bytes())
    tab, log = page
    _open(tab, serve(create_app(store)).url + "/run?name=mug-free-s3")
    tab.wait_for_function("() => document.getElementById('picture').naturalWidth > 0")
    shot = tab.screenshot(full_page=True)
    assert shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 50_000
    (tmp_path / "dashboard.png").write_bytes(shot)
    assert log.errors == []
