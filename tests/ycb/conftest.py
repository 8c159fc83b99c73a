"""A YCB mirror on loopback: a real HTTP server serving the reference copy of the set
(``tests/conftest.py``'s ``YCB_DIR``) under the upstream repositories' ``repo/commit/path`` URLs,
with Range requests, and transfers it can cut off or corrupt on demand."""

from __future__ import annotations

import re
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

# The sources and folders of ../shared/ycb/SOURCE.md, written out independently of the manifest.
_ELPIS = "/elpis-lab/ycb_dataset/de71485f9d582d8d59fd8721442260ead15729b4/"
_ELERAMP = "/eleramp/pybullet-object-models/57cc4007607f6bcbb0a5364ccab7636faf7a91e4/"
_ELPIS_FOLDERS = {"mustard_bottle": "mustard_bottle", "006_mustard_bottle": "mustard_bottle",
                  "mug": "mug", "025_mug": "mug", "power_drill": "power_drill",
                  "035_power_drill": "power_drill", "a_lego_duplo": "lego_duplo",
                  "073-a_lego_duplo": "lego_duplo"}
_ELERAMP_FOLDERS = {"YcbChipsCan": "chips_can", "YcbPowerDrill": "power_drill_upright"}


def shared_file(root: Path, url_path: str) -> Path | None:
    """The file of the reference copy ``root`` an upstream URL path stands for."""
    for prefix, notices in ((_ELPIS, "elpis-lab_ycb_dataset"),
                            (_ELERAMP, "eleramp_pybullet-object-models")):
        if not url_path.startswith(prefix):
            continue
        parts = url_path.removeprefix(prefix).split("/")
        if parts in (["LICENSE"], ["README.md"]):
            return root / "_licenses" / f"{notices}_{parts[0]}"
        if prefix == _ELPIS and len(parts) >= 2 and parts[0] == "ycb":
            folder = _ELPIS_FOLDERS.get(parts[1].removesuffix(".urdf"))
            return None if folder is None else root / folder / "/".join(parts[1:])
        if parts[:2] == ["pybullet_object_models", "ycb_objects"] and len(parts) == 4:
            folder = _ELERAMP_FOLDERS.get(parts[2])
            return None if folder is None else root / folder / parts[3]
    return None


@dataclass
class Mirror:
    """The running server and what it is told to do.

    ``cuts[name]`` transfers of files named ``name`` are closed after half their body;
    files named in ``corrupt`` are served with one byte flipped, those in ``append`` with bytes
    added (as an upstream blob the stored file was derived from); ``requests`` logs every
    ``(path, Range header)``.
    """

    url: str
    cuts: dict[str, int] = field(default_factory=dict)
    corrupt: set[str] = field(default_factory=set)
    append: dict[str, bytes] = field(default_factory=dict)
    requests: list[tuple[str, str | None]] = field(default_factory=list)


def _handler(root: Path, mirror: Mirror) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            ranged = self.headers.get("Range")
            mirror.requests.append((self.path, ranged))
            path = shared_file(root, self.path)
            if path is None or not path.is_file():
                self.send_error(404)
                return
            data = bytearray(path.read_bytes() + mirror.append.get(path.name, b""))
            if path.name in mirror.corrupt:
                data[len(data) // 2] ^= 0xFF
            start = 0
            if ranged:
                match = re.fullmatch(r"bytes=(\d+)-", ranged)
                assert match is not None, ranged
                start = int(match[1])
                if start >= len(data):
                    self.send_error(416)
                    return
                self.send_response(206)
                self.send_header("Content-Range", f"bytes {start}-{len(data) - 1}/{len(data)}")
            else:
                self.send_response(200)
            body = bytes(data[start:])
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            if mirror.cuts.get(path.name, 0) > 0:
                mirror.cuts[path.name] -= 1
                body = body[: len(body) // 2]
            self.wfile.write(body)

        def log_message(self, format: str, *args: object) -> None:
            pass

    return Handler


@pytest.fixture
def mirror(ycb_dir: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Mirror]:
    """A mirror on 127.0.0.1, named by ``$GRASPBO_YCB_MIRROR``; retries do not pause."""
    server = ThreadingHTTPServer(("127.0.0.1", 0), BaseHTTPRequestHandler)
    state = Mirror(f"http://127.0.0.1:{server.server_address[1]}")
    server.RequestHandlerClass = _handler(ycb_dir, state)
    thread = threading.Thread(target=server.serve_forever, args=(0.05,), daemon=True)
    thread.start()
    monkeypatch.setenv("GRASPBO_YCB_MIRROR", state.url)
    monkeypatch.setattr("graspbo.ycb.fetch.RETRY_PAUSE", 0.0)
    yield state
    server.shutdown()
    server.server_close()
    thread.join()
