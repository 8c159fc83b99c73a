"""Write ``schema_v1_with_pending.db``: a store of schema version 1 with pending service trials.

The file was written by the code of schema version 1, where the HTTP service kept its pending
trials in a table ``service_pending`` it created itself next to the run store's tables
(``graspbo.service.pending.PendingTable``). ``test_schema_migration.py`` opens a copy of it with
the current code and checks that it is upgraded in place and loses nothing. The script only runs
against that old code (``graspbo.service.pending`` is gone since); the file is kept, not
rewritten.

Usage, in a checkout of commit 1dbf1e3 (the last of schema 1):
``PYTHONPATH=src python tests/store/data/make_schema_v1_with_pending.py``.
"""

# Import order as in the schema-1 code this script runs with (graspbo.service.pending is gone).
from __future__ import annotations  # noqa: I001

from pathlib import Path

from graspbo.service.config import STUDY_KIND, StudyConfig
from graspbo.service.pending import PendingTable, PendingTrial
from graspbo.store import RunStore, TrialRecord

FIXTURE = Path(__file__).with_name("schema_v1_with_pending.db")

BOX = {"bounds_lower": (-0.04, -0.03, 0.0), "bounds_upper": (0.04, 0.03, 0.1),
       "center": (0.0, 0.0, 0.05)}


def _pose(i: int) -> dict[str, object]:
    return {"position": [0.01 * i, -0.02, 0.07], "orientation": [0.0, 0.0, 0.0, 1.0],
            "stiffness": None}


def _trial(i: int, y: float) -> TrialRecord:
    return TrialRecord(index=i, phase="init" if i < 2 else "bo",
                       x=(0.01 * i, -0.02, 0.07, 0.5 * i), y=y,
                       components={"y": y, "source": "client"}, pose=_pose(i),
                       failure="object_lost" if i == 1 else None,
                       timings={"optimizer": 0.01 * i, "robot": 2.0})


def _pending(run: str, i: int, attempts: int) -> PendingTrial:
    return PendingTrial(run=run, index=i, phase="bo", x=(0.01 * i, -0.02, 0.07, 0.5 * i),
                        pose=_pose(i), asked=1_700_000_000.0 + i,
                        issued=1_700_000_100.0 + i, attempts=attempts, optimizer=0.125)


def main() -> None:
    """Write the fixture (replacing it), as the service of schema version 1 did."""
    for suffix in ("", "-wal", "-shm"):
        FIXTURE.with_name(FIXTURE.name + suffix).unlink(missing_ok=True)
    config = {"kind": STUDY_KIND, **StudyConfig(**BOX, n_init=2, iterations=4).to_dict()}
    with RunStore(FIXTURE) as store:
        table = PendingTable(FIXTURE, busy_timeout=store.busy_timeout)
        store.create_run("study-a", config, 0)
        for i, y in enumerate((0.25, -0.5, 0.75)):
            store.append_trial("study-a", _trial(i, y))
        table.add(_pending("study-a", 3, attempts=1))
        table.reissue(table.get("study-a")[0], now=1_700_000_200.0)
        store.create_run("study-b", config, 1)
        table.add(_pending("study-b", 0, attempts=1))
        store.create_run("plain", {"kind": "optimize", "object": "mug"}, 7)
        for i, y in enumerate((0.5, 0.5)):
            store.append_trial("plain", _trial(i, y))
        store.finish_run("plain")
        table.close()
    assert not FIXTURE.with_name(FIXTURE.name + "-wal").exists()


if __name__ == "__main__":
    main()
