"""graspbo.files: an atomic write never leaves a partial target, even under parallel writers."""

from __future__ import annotations

import multiprocessing
import threading
from pathlib import Path

import pytest

from graspbo.files import atomic_write, atomic_writer

SIZE = 1 << 18  # large enough that a plain write is not one syscall's worth


def _payload(tag: int) -> bytes:
    return bytes([tag]) * SIZE


def _write_many(path: str, tag: int, count: int) -> None:
    for _ in range(count):
        atomic_write(path, _payload(tag))


def _watch(path: Path, stop: threading.Event, seen: list[bytes]) -> None:
    while not stop.is_set():
        try:
            seen.append(path.read_bytes())
        except FileNotFoundError:
            pass


def _check(path: Path, seen: list[bytes], tags: range) -> None:
    whole = {_payload(tag) for tag in tags}
    assert seen, "the reader saw no file"
    assert all(data in whole for data in seen), "a reader saw a partial or mixed file"
    assert path.read_bytes() in whole
    assert [p.name for p in path.parent.iterdir()] == [path.name], "temporary files were left"


def test_threads_writing_one_target_never_expose_a_partial_file(tmp_path: Path) -> None:
    path = tmp_path / "target.bin"
    atomic_write(path, _payload(0))
    stop, seen = threading.Event(), []
    reader = threading.Thread(target=_watch, args=(path, stop, seen))
    reader.start()
    writers = [threading.Thread(target=_write_many, args=(str(path), tag, 20)) for tag in range(4)]
    for writer in writers:
        writer.start()
    for writer in writers:
        writer.join()
    stop.set()
    reader.join()
    _check(path, seen, range(4))


def test_processes_writing_one_target_never_expose_a_partial_file(tmp_path: Path) -> None:
    path = tmp_path / "target.bin"
    atomic_write(path, _payload(0))
    stop, seen = threading.Event(), []
    reader = threading.Thread(target=_watch, args=(path, stop, seen))
    reader.start()
    context = multiprocessing.get_context("spawn")
    workers = [context.Process(target=_write_many, args=(str(path), tag, 20))
               for tag in range(1, 3)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    stop.set()
    reader.join()
    assert all(worker.exitcode == 0 for worker in workers)
    _check(path, seen, range(3))


def test_a_failed_write_leaves_the_target_and_no_temporary(tmp_path: Path) -> None:
    path = tmp_path / "sub" / "target.txt"
    atomic_write(path, "old")
    with pytest.raises(RuntimeError), atomic_writer(path) as stream:
        stream.write(b"new, half")
        raise RuntimeError("interrupted")
    assert path.read_text() == "old"
    assert [p.name for p in path.parent.iterdir()] == ["target.txt"]
