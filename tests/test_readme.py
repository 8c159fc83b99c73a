"""The README's library snippets run as written; its service steps fit together."""

import re
import shlex
import sys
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


def test_the_service_steps_drive_the_server_they_start():
    sys.path.insert(0, str(README.parent / "examples"))
    from loopback_robot import build_parser

    blocks = re.findall(r"^```(\w*)\n(.*?)^```", README.read_text(), re.S | re.M)
    block = next(text for language, text in blocks
                 if not language and "examples/loopback_robot.py" in text)
    commands = [shlex.split(line) for line in block.replace("\\\n", " ").splitlines()]
    serve = next(c for c in commands if c[:2] == ["graspbo", "serve"])
    example = next(c for c in commands if "examples/loopback_robot.py" in c)
    options = build_parser().parse_args(example[example.index("examples/loopback_robot.py")
                                                + 1:])
    host, port = serve[serve.index("--host") + 1], serve[serve.index("--port") + 1]
    assert options.url == f"http://{host}:{port}"
    assert options.token_file == Path(serve[serve.index("--token-file") + 1])
