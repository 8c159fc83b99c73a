"""This process's claim on a run while it works on it: a heartbeat, and a word when it stops.

:func:`owned_run` claims the run in the store (:mod:`graspbo.store.owners`) once the run is
open and exists, beats every :data:`~graspbo.store.owners.BEAT_INTERVAL` seconds from a thread
of its own (with its own connection: a store object belongs to its thread), and when the block is
left by an exception before the run is finished (Ctrl-C, a failure) records that the process
stopped, so readers show the run as interrupted instead of running forever.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from graspbo.store import RunNotFoundError, RunStore, StoreError
from graspbo.store.owners import BEAT_INTERVAL

#: Seconds between two looks for a run not yet created (the loop creates it when it starts).
_CLAIM_RETRY = 0.2


class _Heart(threading.Thread):
    """Claims the run ``name`` as soon as it exists (unless ``claimed``), then beats until
    stopped."""

    def __init__(self, store_path: Path, name: str, interval: float) -> None:
        super().__init__(name=f"heartbeat of {name}", daemon=True)
        self.store_path, self.run_name, self.interval = store_path, name, interval
        self.stopped = threading.Event()
        self.claimed = False

    def run(self) -> None:
        try:
            with RunStore(self.store_path) as store:
                while not self.claimed and not self.stopped.is_set():
                    try:
                        store.claim_run(self.run_name)
                        break
                    except RunNotFoundError:
                        self.stopped.wait(_CLAIM_RETRY)
                while not self.stopped.wait(self.interval):
                    store.beat(self.run_name)
        except StoreError:
            pass  # a store that cannot take a beat (locked for long) must not stop the run


class Ownership:
    """The handle :func:`owned_run` yields: :meth:`start` once the run is open for work."""

    def __init__(self, store_path: Path, name: str, interval: float) -> None:
        self._heart = _Heart(store_path, name, interval)

    @property
    def started(self) -> bool:
        """Whether :meth:`start` was called."""
        return self._heart.is_alive() or self._heart.stopped.is_set()

    def start(self) -> None:
        """Claim the run and beat; calls after the first do nothing.

        The claim is made before this returns when the run exists (so a process killed right
        after shows as gone, not as running forever), else by the beating thread as soon as
        the run is created.
        """
        if self.started:
            return
        heart = self._heart
        try:
            with RunStore(heart.store_path) as store:
                store.claim_run(heart.run_name)
            heart.claimed = True
        except (RunNotFoundError, StoreError):
            pass  # not created yet, or the store is busy: the thread claims it
        heart.start()

    def stop(self) -> None:
        """Stop beating (the run ended, or the block left)."""
        self._heart.stopped.set()
        if self._heart.is_alive():
            self._heart.join()


@contextmanager
def owned_run(store_path: Path, name: str, *,
              interval: float = BEAT_INTERVAL) -> Iterator[Ownership]:
    """Own the run ``name`` of the store ``store_path`` while the block works on it (see the
    module docstring), with its child runs (``name/...``: a check, a campaign's optimizations).

    Nothing is written until the block calls :meth:`Ownership.start` (once the run is open: a
    refusal before that leaves the store as it was), but for Ctrl-C, which is always recorded.

    Parameters
    ----------
    store_path : Path
        The store the block writes the run to.
    name : str
        The run; it may not exist yet when the block starts.
    interval : float
        Seconds between heartbeats.
    """
    ownership = Ownership(store_path, name, interval)
    try:
        yield ownership
    except KeyboardInterrupt:
        ownership.stop()
        _record_stop(store_path, name, "interrupted")
        raise
    except BaseException:
        started = ownership.started
        ownership.stop()
        if started:
            _record_stop(store_path, name, "failed")
        raise
    ownership.stop()


def _record_stop(store_path: Path, name: str, reason: str) -> None:
    """Record that this process stopped working on ``name``, unless the run is finished (or
    was never created)."""
    try:
        with RunStore(store_path) as store:
            if store.get_run(name).status == "finished":
                return
            store.claim_run(name)  # the beat thread may not have claimed it (all) yet
            store.release_run(name, reason)
    except (RunNotFoundError, StoreError):
        pass


__all__ = ["Ownership", "owned_run"]
