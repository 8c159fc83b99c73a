"""Regenerate the README's "Optimize a grasp" example from a real run.

Runs ``graspbo optimize`` with the command shown in the README (with the real YCB meshes when
``GRASPBO_YCB_DIR`` names their folder, shown as ``<ycb>``), copies its two pictures to
``docs/images/`` and replaces the text between the README's example markers with the command
and the table it printed. Run from the repository root:
``.venv/bin/python scripts/readme_example.py``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- optimize-example:start -->", "<!-- optimize-example:end -->"
ARGS = ["mustard_bottle", "--init", "20", "--iterations", "50", "--seed", "0"]


def main() -> int:
    with tempfile.TemporaryDirectory() as scratch:
        store = Path(scratch) / "runs.db"
        command = [sys.executable, "-m", "graspbo", "optimize", *ARGS, "--store", str(store),
                   "--name", "example", "-q"]
        table = subprocess.run(command, check=True, capture_output=True, text=True,
                               env={**os.environ, "COLUMNS": "100"}).stdout
        summary = json.loads((store.parent / "runs-files" / "example" / "summary.json").read_text())
        images = ROOT / "docs" / "images"
        images.mkdir(parents=True, exist_ok=True)
        for key in ("best_grasp", "convergence"):
            shutil.copyfile(summary["files"][key], images / f"optimize_{key}.png")
    table = "\n".join(line for line in table.splitlines() if not line.startswith(
        ("best_grasp:", "convergence:", "summary:")))
    table = re.sub(r"/tmp/\S+", "...", table).rstrip()
    # The YCB meshes' folder is the reader's own (what `graspbo ycb fetch` filled).
    ycb = os.environ.get("GRASPBO_YCB_DIR")
    if ycb:
        table = table.replace(str(Path(ycb).resolve()) + "/", "<ycb>/").replace(
            ycb.rstrip("/") + "/", "<ycb>/")
    block = "\n".join([
        START,
        "```",
        "$ graspbo optimize " + " ".join(ARGS),
        table,
        "```",
        "",
        "![best grasp, two views](docs/images/optimize_best_grasp.png)",
        "",
        "![convergence: y per trial and best so far](docs/images/optimize_convergence.png)",
        END,
    ])
    readme = ROOT / "README.md"
    text = readme.read_text()
    if START not in text or END not in text:
        raise SystemExit(f"README.md has no {START} ... {END} markers")
    before, rest = text.split(START, 1)
    _, after = rest.split(END, 1)
    readme.write_text(before + block + after)
    print(f"README example updated (best y {summary['best_y']:.3f}).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
