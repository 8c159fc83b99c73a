"""Issue 32, defect 12: the README's "Drive a real robot" section shows what the server returns
(its curl session is replayed on a real server, number for number) and names both examples."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from service_harness import Server

README = Path(__file__).resolve().parents[2] / "README.md"


def _section() -> str:
    text = README.read_text(encoding="utf-8")
    start = text.index("## Drive a real robot")
    end = text.find("\n## ", start + 1)
    return text[start:end if end >= 0 else None]


def _curl_session() -> str:
    section = _section()
    start = section.index("**A curl session**")
    return section[section.index("```", start) + 3:section.index("```\n\nFrom a shell", start)]


def _numbers(key: str, text: str) -> list[float]:
    """The first JSON array of numbers named ``key`` in ``text``."""
    found = re.search(rf'"{key}":\[([-0-9.,\s]+)\]', text)
    assert found is not None, key
    return [float(v) for v in found.group(1).split(",")]


def test_the_curl_session_shows_the_servers_replies(shared_server: Server) -> None:
    session = _curl_session()
    create, tell = re.findall(r"-d '(.*?)'", session, re.S)[:2]
    assert '"name"' in create and '"report"' in tell
    client = shared_server.client()
    created = client.create_study(**json.loads(create))
    asked = client.ask(created["name"])
    shown = session[session.index("/studies/pringles/ask"):]
    world = asked["pose"]["world"]
    for key, served in (("x", asked["x"]), ("position", world["position"]),
                        ("orientation", world["orientation"])):
        assert _numbers(key, shown) == pytest.approx(served, abs=6e-5), key
    told = client.tell(created["name"], **json.loads(tell))
    shown_y = re.search(r'"trial":0,"y":([0-9.]+),"components"', session)
    assert shown_y is not None and float(shown_y.group(1)) == pytest.approx(told["y"], abs=6e-5)
    answer = client.status(created["name"])["answer"]
    shown_answer = session[session.index('{"answer":{'):]
    assert _numbers("quaternion", shown_answer) == pytest.approx(
        answer["pose"]["quaternion"], abs=6e-5)
    assert _numbers("position", shown_answer) == pytest.approx(
        answer["pose"]["position"], abs=6e-5)


def test_the_section_names_both_examples() -> None:
    section = _section()
    for example in ("examples/loopback_robot.py", "examples/simulated_robot.py"):
        assert example in section
        assert (README.parent / example).is_file()
