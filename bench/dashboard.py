"""Benchmark of the dashboard's run page on a store holding one run of 10,000 trials.

Writes the store (through :class:`graspbo.store.RunStore`, trials of realistic shape; the run
stays running), starts ``graspbo dashboard`` on it and times, from this process: the run's JSON
endpoint right after another process appended a trial (the server reads the run again) and
again at the same trial count (from its cache), a poll that finds no new trial, the run page's
HTML, the run list, and, when Playwright and Chromium are installed, the whole page in a
headless browser: from the start of the navigation until the charts and the table are drawn
(the page's ``dashboard-drawn`` performance mark), a fresh browser context each time, both
right after a new trial and at the same trial count. Prints a markdown table of medians; the
machine is noted. Target: the run page loads in under a second. Usage::

    OMP_NUM_THREADS=1 python bench/dashboard.py [--trials 10000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from urllib.parse import quote

import httpx

from grasp_peers.machine import machine_description  # bench/ is on sys.path as a script

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "dashboard"))
from fake_runs import fake_trial, write_run

from graspbo.dashboard.process import start_dashboard
from graspbo.store import RunStore

RUN = "bench/mug/free/r00"
CHROMIUM = os.environ.get("GRASPBO_CHROMIUM", "/usr/bin/chromium")


def _timed(action: Callable[[], tuple[float, str]], repeats: int,
           before: Callable[[], None] | None = None) -> tuple[list[float], str]:
    """Seconds of each of ``repeats`` calls of ``action`` (after one warm-up), each after
    ``before`` when given, and what the last call said about its response."""
    action()
    times, note = [], ""
    for _ in range(repeats):
        if before is not None:
            before()
        seconds, note = action()
        times.append(seconds)
    return times, note


def _get(client: httpx.Client, path: str) -> Callable[[], tuple[float, str]]:
    def get() -> tuple[float, str]:
        start = time.perf_counter()
        reply = client.get(path)
        reply.raise_for_status()
        return time.perf_counter() - start, f"{len(reply.content) / 1e6:.2f} MB"

    return get


def _browser_page(url: str) -> tuple[Callable[[], tuple[float, str]], Callable[[], None]] | str:
    """The browser measurement and how to close the browser, or why it is skipped."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return "skipped: playwright is not installed"
    if not Path(CHROMIUM).is_file():
        return f"skipped: no Chromium at {CHROMIUM}"
    playwright = sync_playwright().start()
    browser = playwright.chromium.launch(executable_path=CHROMIUM)

    def load() -> tuple[float, str]:
        context = browser.new_context(viewport={"width": 1400, "height": 1000})
        page = context.new_page()
        page.goto(url)
        page.wait_for_function("() => document.body.dataset.trials", timeout=30_000)
        drawn = page.evaluate("performance.getEntriesByName('dashboard-drawn')[0].startTime")
        rows = page.locator("#trials tbody tr").count()
        context.close()
        return drawn / 1000, f"{rows} table rows shown"

    def close() -> None:
        browser.close()
        playwright.stop()

    return load, close


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    load_at_start = os.getloadavg()
    rows: list[tuple[str, list[float] | str, str]] = []
    with tempfile.TemporaryDirectory(prefix="graspbo-bench-dashboard-") as folder:
        store = Path(folder) / "runs.db"
        start = time.perf_counter()
        with RunStore(store) as writing:
            write_run(writing, RUN, args.trials, n_init=20, finish=False)
        written = time.perf_counter() - start
        process, url = start_dashboard(store)
        name = quote(RUN, safe="")
        appended = [args.trials]

        def append() -> None:
            with RunStore(store) as writing:  # another process's writer, as far as the server is
                writing.append_trial(RUN, fake_trial(appended[0], n_init=20))
            appended[0] += 1

        try:
            with httpx.Client(base_url=url, timeout=60) as client:
                run = _get(client, f"api/run?name={name}")
                rows.append(("GET api/run, after a new trial", *_timed(run, args.repeats, append)))
                rows.append(("GET api/run, same trial count", *_timed(run, args.repeats)))
                for label, path in [
                    ("GET api/run, poll without new trial", f"api/run?name={name}&known="),
                    ("GET run page (HTML)", f"run?name={name}"),
                    ("GET api/runs (run list)", "api/runs"),
                ]:
                    if path.endswith("known="):
                        path += str(appended[0])
                    rows.append((label, *_timed(_get(client, path), args.repeats)))
            browser = _browser_page(f"{url}run?name={name}")
            label = "run page in Chromium until charts and table drawn"
            if isinstance(browser, str):
                rows.append((label, browser, ""))
            else:
                load, close = browser
                rows.append((label + ", after a new trial", *_timed(load, args.repeats, append)))
                rows.append((label + ", same trial count", *_timed(load, args.repeats)))
                close()
        finally:
            process.terminate()
            process.wait(timeout=30)
    print(f"dashboard, one running run of {args.trials} trials (store written in {written:.1f} s),"
          f" {args.repeats} repeats after a warm-up\n")
    print("| measurement | median | min | max | response |")
    print("|---|---|---|---|---|")
    for label, times, note in rows:
        if isinstance(times, str):
            print(f"| {label} | {times} | | | |")
        else:
            ms = [1000 * t for t in times]
            print(f"| {label} | {statistics.median(ms):.0f} ms | {min(ms):.0f} ms "
                  f"| {max(ms):.0f} ms | {note} |")
    print(f"\nmachine: {machine_description(load_at_start)}")


if __name__ == "__main__":
    main()
