"""Write ``schema_v2_with_sessions.db``: a store of schema version 2 holding campaign sessions.

The file was written by the code of schema version 2, where a campaign recorded each of its
invocations as a run ``<campaign>/session-<time>`` of kind ``"campaign_session"`` whose single
trial held the invocation's wall time as its y. ``test_schema_migration.py`` opens a copy of it
with the current code and checks that the sessions move to their own table and nothing else
changes. The script only runs against that old code (``_record_session`` writes a session table
since); the file is kept, not rewritten.

Usage, in a checkout of commit 8c9d265 (the last of schema 2):
``PYTHONPATH=src python tests/store/data/make_schema_v2_with_sessions.py``.
"""

from __future__ import annotations

from pathlib import Path

from graspbo.experiments.campaign import CampaignReport, CampaignSpec, _record_session
from graspbo.store import RunStore, TrialRecord

FIXTURE = Path(__file__).with_name("schema_v2_with_sessions.db")


def _trial(i: int, y: float) -> TrialRecord:
    return TrialRecord(index=i, phase="init", x=(0.01 * i, -0.02, 0.07, 0.5 * i), y=y,
                       components={"y": y}, timings={"simulation": 1.0 + i})


def main() -> None:
    """Write the fixture (replacing it), as a campaign of schema version 2 did."""
    for suffix in ("", "-wal", "-shm"):
        FIXTURE.with_name(FIXTURE.name + suffix).unlink(missing_ok=True)
    spec = CampaignSpec("ablation", name="objects-5+5", objects=("chips_can",), reps=1,
                        n_init=5, iterations=5)
    with RunStore(FIXTURE) as store:
        store.create_run("objects-5+5", spec.record(), 0)
        store.create_run("objects-5+5/chips_can/r00", {"kind": "optimize", "object": "chips_can"},
                         11)
        for i, y in enumerate((0.25, 0.5)):
            store.append_trial("objects-5+5/chips_can/r00", _trial(i, y))
        for started, seconds in (("2024-05-01T10:00:00+00:00", 4.009),
                                 ("2024-05-01T11:00:00+00:00", 2.5)):
            report = CampaignReport("objects-5+5", total=2, skipped=1, wall_time=seconds,
                                    code="abc1234")
            _record_session(store, spec, "objects-5+5", "2 local processes", started, report)
        # An invocation killed between creating its session run and storing its trial.
        store.create_run("objects-5+5/session-2024-05-01T12:00:00+00:00",
                         {"kind": "campaign_session", "campaign": "objects-5+5",
                          "started": "2024-05-01T12:00:00+00:00", "backend": "1 process",
                          "machine": {}, "reps": 1, "code": None, "objects": None}, 0)
        store.create_run("plain", {"kind": "optimize", "object": "mug"}, 7)
        store.append_trial("plain", _trial(0, 0.75), finish=True)
    assert not FIXTURE.with_name(FIXTURE.name + "-wal").exists()


if __name__ == "__main__":
    main()
