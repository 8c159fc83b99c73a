"""The reader base of the run stores: the read-only store is a reader without writers, and the
writable store is a reader with them."""

from __future__ import annotations

from pathlib import Path

import pytest
from store_helpers import make_trial

from graspbo.store import ReadOnlyRunStore, RunReader, RunStore

#: Every public method of the writable store that changes the file.
WRITERS = ("create_run", "ensure_run", "finish_run", "update_run_config", "append_trial",
           "add_pending", "reissue_pending", "add_session", "claim_run", "beat", "release_run",
           "delete_run", "rename_run")


@pytest.fixture
def store(tmp_path: Path, rng) -> Path:
    """A store of one run ``mug`` with two trials."""
    path = tmp_path / "runs.db"
    with RunStore(path) as opened:
        opened.create_run("mug", {"kind": "optimize"}, 0)
        for index in range(2):
            opened.append_trial("mug", make_trial(index, rng))
    return path


def test_the_read_only_store_is_a_reader_without_writers(store: Path) -> None:
    with ReadOnlyRunStore(store) as reader:
        assert isinstance(reader, RunReader)
        assert not isinstance(reader, RunStore)
        for name in WRITERS:
            assert not hasattr(reader, name), name
        assert [trial.index for trial in reader.trials("mug")] == [0, 1]
        assert reader.deletion("mug", force=True)[0].name == "mug"


def test_the_writable_store_is_a_reader_with_every_writer(store: Path) -> None:
    with RunStore(store) as writer:
        assert isinstance(writer, RunReader)
        for name in WRITERS:
            assert callable(getattr(writer, name)), name
        assert not [name for name in WRITERS if hasattr(RunReader, name)]
