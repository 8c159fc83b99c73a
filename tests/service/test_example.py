"""The loopback example: the simulator plays the robot over HTTP, scored by the server, and
finds what the in-process optimizer finds with the same seed; with ``url`` it drives a running
server, as the README's steps do."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
from loopback_robot import main, run_loopback


@pytest.mark.slow
def test_the_example_loop_completes_and_matches_the_in_process_optimizer(tmp_path) -> None:
    log = io.StringIO()
    summary = run_loopback(object_name="mustard_bottle", n_init=4, iterations=2,
                           hyperparameters="map", compare=True, workdir=tmp_path, log=log)
    http, local = summary["http"], summary["in_process"]
    assert len(http["ys"]) == len(local["ys"]) == 6
    assert log.getvalue().count("trial ") == 6
    # The initial design does not depend on the scores: same poses, same readings, same y.
    np.testing.assert_allclose(http["ys"][:4], local["ys"][:4], atol=1e-6)
    best_http, best_local = http["best"], local["best"]
    assert best_http["components"]["Q_c"] == best_local["components"]["Q_c"]
    assert best_http["components"]["Q_f"] == best_local["components"]["Q_f"]
    assert abs(best_http["y"] - best_local["y"]) <= 0.05
    assert best_http["components"]["source"] == "report"
    assert isinstance(http["lift_success"], bool)
    assert (tmp_path / "studies.db").is_file()


@pytest.mark.slow
def test_the_example_drives_a_running_server_given_its_url(start, tmp_path) -> None:
    server = start()
    summary = run_loopback(object_name="mustard_bottle", n_init=2, iterations=1,
                           hyperparameters="map", url=server.url, token_file=server.token_file,
                           study="readme", workdir=tmp_path / "work", log=io.StringIO())
    assert summary["url"] == server.url and len(summary["http"]["ys"]) == 3
    status = server.client().status("readme")
    assert status["n_told"] == 3 and status["status"] == "finished"
    assert not (tmp_path / "work" / "studies.db").exists()  # no server of its own


@pytest.mark.slow
def test_the_example_resumes_a_study_to_another_budget_only_when_told(start, tmp_path,
                                                                      capsys) -> None:
    server = start()
    options = ["--object", "mustard_bottle", "--init", "2", "--hyperparameters", "map",
               "--url", server.url, "--token-file", str(server.token_file), "--study", "grow",
               "--json"]
    main([*options, "--iterations", "0"])
    capsys.readouterr()
    with pytest.raises(SystemExit) as refused:
        main([*options, "--iterations", "1"])
    assert refused.value.code == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "iterations 0 (now 1)" in error
    assert "extend_budget: true" in error
    main([*options, "--iterations", "1", "--extend-budget"])
    status = server.client().status("grow")
    assert (status["n_told"], status["n_trials"], status["status"]) == (3, 3, "finished")
