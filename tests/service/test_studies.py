"""The study service without HTTP: pending trials, timeouts, rebuilding after a restart, trials
stored by another process, and what a study refuses."""

from __future__ import annotations

import numpy as np
import pytest
from service_harness import BOX, Clock, box_y

from graspbo.robot import FingertipReading, RobotReport
from graspbo.service import (
    InvalidInputError,
    StudyConfig,
    StudyConflictError,
    StudyNotFoundError,
    StudyService,
)
from graspbo.store import RunStore, TrialRecord


def test_pending_trial_is_handed_out_again_only_after_its_timeout(tmp_path) -> None:
    clock = Clock()
    service = StudyService(tmp_path / "s.db", clock=clock)
    service.create("t", StudyConfig(**BOX, n_init=2, iterations=0, pending_timeout=30.0))
    first = service.ask("t")
    clock.now += 29.0
    with pytest.raises(StudyConflictError, match="pending"):
        service.ask("t")
    assert service.status("t")["pending"][0]["reissue_in"] == pytest.approx(1.0)
    clock.now += 1.0
    again = service.ask("t")
    assert again["reissued"] and again["attempts"] == 2
    assert (again["trial"], again["x"], again["pose"]) == (first["trial"], first["x"],
                                                          first["pose"])
    # The timeout counts from the latest hand-out.
    clock.now += 10.0
    with pytest.raises(StudyConflictError):
        service.ask("t")
    assert service.ask("t", reissue=True)["attempts"] == 3


@pytest.mark.parametrize("optimizer", ["sobol", "bo"])
def test_a_restarted_service_proposes_what_the_uninterrupted_one_would(tmp_path,
                                                                      optimizer) -> None:
    config = StudyConfig(**BOX, n_init=3, iterations=3, optimizer=optimizer,
                         hyperparameters="map", seed=3)
    reference = StudyService(tmp_path / "a.db")
    reference.create("s", config)
    expected = []
    for _ in range(config.n_trials):
        trial = reference.ask("s")
        expected.append(trial["x"])
        reference.tell("s", trial=trial["trial"], y=box_y(trial["x"]))
    proposed = []
    service = StudyService(tmp_path / "b.db")
    service.create("s", config)
    for index in range(config.n_trials):
        if index in (2, 4):  # a fresh service: the optimizer is rebuilt from the store
            service = StudyService(tmp_path / "b.db")
        trial = service.ask("s")
        proposed.append(trial["x"])
        service.tell("s", trial=trial["trial"], y=box_y(trial["x"]))
    np.testing.assert_allclose(proposed, expected, rtol=0, atol=1e-9)


def test_a_pending_trial_stored_by_another_process_is_resolved(tmp_path) -> None:
    service = StudyService(tmp_path / "s.db")
    service.create("t", StudyConfig(**BOX, n_init=3, iterations=0))
    trial = service.ask("t")
    # Another connection stores the trial: its pending row goes in the same transaction.
    with RunStore(tmp_path / "s.db") as store:
        store.append_trial("t", TrialRecord(index=trial["trial"], phase="init",
                                            x=tuple(trial["x"]), y=0.25))
    fresh = StudyService(tmp_path / "s.db")
    status = fresh.status("t")
    assert status["pending"] == [] and status["n_told"] == 1
    with pytest.raises(StudyConflictError, match="already told"):
        fresh.tell("t", trial=trial["trial"], y=0.5)
    assert fresh.ask("t")["trial"] == 1
    with RunStore(tmp_path / "s.db") as store:
        assert [row.index for row in store.pending("t")] == [1]


def test_refusals_write_nothing(tmp_path) -> None:
    service = StudyService(tmp_path / "s.db")
    service.create("t", StudyConfig(**BOX, n_init=2, iterations=0))
    with pytest.raises(StudyNotFoundError):
        service.ask("missing")
    with pytest.raises(StudyNotFoundError, match="no pending trial"):
        service.tell("t", trial=0, y=0.1)
    with pytest.raises(InvalidInputError) as error:
        service.tell("t", x=[0.0, 0.0, 1.0, 0.0], y=0.1)
    assert error.value.location == ("body", "x", 2)
    trial = service.ask("t")
    with pytest.raises(StudyConflictError, match="pending"):
        service.tell("t", x=[0.0, 0.0, 0.05, 0.0], y=0.1)
    bad = RobotReport(fingertips=(FingertipReading(np.zeros((3, 3, 3)), [0, 0, 0],
                                                   [0, 0, 0, 1]),) * 3)
    with pytest.raises(InvalidInputError) as error:
        service.tell("t", trial=trial["trial"], report=bad)
    assert error.value.location == ("body", "report", "fingertips", 0, "taxels")
    assert service.status("t")["n_told"] == 0
    assert [row["trial"] for row in service.status("t")["pending"]] == [trial["trial"]]


def test_runs_of_the_optimize_command_are_not_studies(tmp_path) -> None:
    with RunStore(tmp_path / "s.db") as store:
        store.create_run("plain", {"kind": "optimize"}, 0)
    service = StudyService(tmp_path / "s.db")
    with pytest.raises(StudyNotFoundError, match="not a study"):
        service.status("plain")
    with pytest.raises(StudyConflictError, match="not a study"):
        service.create("plain", StudyConfig(**BOX))
    assert service.names() == []


def test_study_config_round_trips_and_validates() -> None:
    config = StudyConfig(**BOX, objective="ar", weights=(0.5, 0.5, 0.0, 0.0), seed=4)
    assert StudyConfig.from_dict(config.to_dict()) == config
    corner = np.array([0.04, 0.03, 0.1]) - np.array(BOX["center"])
    assert config.torque_scale == pytest.approx(np.linalg.norm(corner))
    with pytest.raises(ValueError, match="weights"):
        StudyConfig(**BOX, weights=(0.5, 0.6, 0.0, 0.0))
    with pytest.raises(ValueError, match="4 entries"):
        StudyConfig(**BOX, weights=())
    supported = StudyConfig(**BOX, weights=(0.0, 0.5, 0.0, 0.0, 0.5))
    assert StudyConfig.from_dict(supported.to_dict()) == supported
    assert supported.scoring.weights.as_tuple() == (0.0, 0.5, 0.0, 0.0, 0.5)
    with pytest.raises(ValueError, match="center"):
        StudyConfig(**{**BOX, "center": (1.0, 0.0, 0.05)})
    with pytest.raises(ValueError, match="objective"):
        StudyConfig(**BOX, objective="best")
