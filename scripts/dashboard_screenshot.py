"""Take the README's dashboard screenshot: a run's page in headless Chromium.

Starts ``graspbo dashboard`` on the store, opens the run's page in Debian's Chromium through
Playwright (``pip install 'graspbo[dashboard-test]'``; no browser is downloaded) and saves
the page as a PNG. Run from the repository root::

    .venv/bin/python scripts/dashboard_screenshot.py --store runs.db --run NAME \\
        --out docs/images/dashboard.png
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from urllib.parse import quote

from playwright.sync_api import sync_playwright

from graspbo.dashboard.process import start_dashboard


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--store", type=Path, required=True)
    parser.add_argument("--run", required=True)
    parser.add_argument("--out", type=Path, default=Path("docs/images/dashboard.png"))
    parser.add_argument("--chromium", default=os.environ.get("GRASPBO_CHROMIUM",
                                                             "/usr/bin/chromium"))
    args = parser.parse_args()
    process, url = start_dashboard(args.store)
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=args.chromium)
            page = browser.new_page(viewport={"width": 1400, "height": 900})
            page.goto(f"{url}run?name={quote(args.run, safe='')}")
            page.wait_for_function("() => document.body.dataset.trials")
            if page.evaluate("() => !document.getElementById('picture-section').hidden"):
                page.wait_for_function(
                    "() => document.getElementById('picture').naturalWidth > 0")
            time.sleep(0.5)
            page.screenshot(path=str(args.out), full_page=True)
            browser.close()
    finally:
        process.terminate()
        process.wait(timeout=30)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
