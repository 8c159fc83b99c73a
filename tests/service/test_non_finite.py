"""Issue 32, defect 6: NaN and infinities in a told result are refused in one line, by the client
before anything is sent (``graspbo tell`` exits 2) and by the server with a 422 naming the field
when they arrive raw; nothing is written either way."""

from __future__ import annotations

import math

import httpx
import pytest
from service_harness import BOX_STUDY, Server, store_snapshot
from typer.testing import CliRunner

from graspbo.cli import app
from graspbo.robot import NonFiniteError


@pytest.fixture(scope="module")
def study(shared_server: Server) -> str:
    shared_server.client().create_study("finite", n_init=2, iterations=0, optimizer="sobol",
                                        **BOX_STUDY)
    return "finite"


def _asked(server: Server, study: str) -> int:
    client = server.client()
    asked = client.ask(study, reissue=True) if client.pending(study) else client.ask(study)
    return int(asked["trial"])


_NAN_REPORT = ('{"fingertips": [], "lift": {"success": true, "rise": NaN, "slip": 0.0}, '
               '"joint_angles": [0.1, Infinity]}')


@pytest.mark.parametrize(("told", "field"), [
    (["--y", "nan"], "body.y"),
    (["--y", "inf"], "body.y"),
    (["--y", "-inf"], "body.y"),
    (["--y", "0.5", "--seconds", "inf"], "body.seconds"),
    (["--report", "REPORT"], "body.report.lift.rise"),
])
def test_tell_refuses_non_finite_numbers_in_one_line_with_exit_2(
    shared_server: Server, study: str, tmp_path, told: list[str], field: str,
) -> None:
    trial = _asked(shared_server, study)
    report = tmp_path / "report.json"
    report.write_text(_NAN_REPORT)
    told = [str(report) if arg == "REPORT" else arg for arg in told]
    before = store_snapshot(shared_server.store)
    result = CliRunner().invoke(app, [
        "tell", study, str(trial), *told, "--url", shared_server.url,
        "--token-file", str(shared_server.token_file)])
    assert result.exit_code == 2, result.output
    assert result.stderr.count("\n") == 1 and field in result.stderr
    assert "not a finite number" in result.stderr and result.stdout == ""
    assert store_snapshot(shared_server.store) == before


def test_the_python_client_sends_nothing_non_finite(shared_server: Server, study: str) -> None:
    trial = _asked(shared_server, study)
    client = shared_server.client()
    before = store_snapshot(shared_server.store)
    with pytest.raises(NonFiniteError) as error:
        client.tell(study, trial, y=math.nan)
    assert error.value.location == "body.y" and math.isnan(error.value.value)
    with pytest.raises(NonFiniteError) as error:
        client.create_study("other", n_init=2, **{**BOX_STUDY, "center": [0.0, 0.0, math.inf]})
    assert error.value.location == "body.center.2"
    assert store_snapshot(shared_server.store) == before
    assert client.tell(study, trial, y=0.25)["y"] == 0.25


@pytest.mark.parametrize(("body", "location"), [
    ({"y": "NaN"}, ["body", "y"]),
    ({"y": "-Infinity"}, ["body", "y"]),
    ({"y": "1e999"}, ["body", "y"]),  # overflows to infinity when parsed
    ({"y": "0.5", "seconds": "Infinity"}, ["body", "seconds"]),
    ({"report": '{"fingertips": [], "object_center": [0, 0, NaN]}'},
     ["body", "report", "object_center", 2]),
])
def test_the_server_refuses_raw_non_finite_numbers_with_422(
    shared_server: Server, study: str, body: dict[str, str], location: list,
) -> None:
    trial = _asked(shared_server, study)
    text = "{" + ", ".join([f'"trial": {trial}', *(f'"{k}": {v}' for k, v in body.items())]) + "}"
    before = store_snapshot(shared_server.store)
    response = httpx.post(f"{shared_server.url}/studies/{study}/tell", content=text,
                          headers={"Authorization": f"Bearer {shared_server.token}",
                                   "Content-Type": "application/json"})
    assert response.status_code == 422, response.text
    detail = response.json()["detail"]
    assert [item["loc"] for item in detail] == [location]
    assert "finite" in detail[0]["msg"]
    assert store_snapshot(shared_server.store) == before
