"""The README's library snippets run as written."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
SNIPPETS = [block for block in re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
            if "my_robot" not in block]  # the robot snippet needs a robot


@pytest.mark.parametrize("snippet", SNIPPETS, ids=[s.splitlines()[0] for s in SNIPPETS])
def test_snippet_runs(snippet, capsys):
    exec(compile(snippet, str(README), "exec"), {})
    assert "Traceback" not in capsys.readouterr().out


def test_grasp_snippet_is_in_force_closure(capsys):
    snippet = next(s for s in SNIPPETS if "grasp_metrics" in s)
    exec(compile(snippet, str(README), "exec"), {})
    closure, eps, quality = capsys.readouterr().out.split()
    assert closure == "True" and 0.0 < float(eps) <= 1.0 and 0.0 < float(quality) <= 1.0
