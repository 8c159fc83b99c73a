"""Download, verify and store the YCB objects of the manifest; check what a directory holds.

A file is downloaded into ``DIR/.partial/`` (resuming a cut-off transfer with an HTTP Range
request), checked against its sha256, and moved into place only when every file of its object
has been checked, the URDF last: a YCB directory never holds a file that does not verify, and a
URDF there means its meshes are there too. A failed fetch removes what it staged and the
folders it created, except the bytes of a transfer that was cut off (and the folders holding
them), which the next fetch resumes from.
"""

from __future__ import annotations

import hashlib
import http.client
import os
import re
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path

from graspbo import __version__
from graspbo.cache import cache_dir
from graspbo.ycb.manifest import OBJECTS, YcbFile, YcbObject

#: Environment variable replacing the base URL (a mirror or a test server).
MIRROR_ENV = "GRASPBO_YCB_MIRROR"
#: Staging folder inside a YCB directory.
STAGING = ".partial"
#: Attempts per file when the transfer is cut off mid-file (each resumes the previous one).
ATTEMPTS = 3
#: Pause before the n-th retry, seconds (times n).
RETRY_PAUSE = 0.5
#: Socket timeout, seconds.
TIMEOUT = 30.0
_CHUNK = 1 << 16


class FetchError(Exception):
    """A download or store that failed; the message is one line for the user."""


class _Interrupted(Exception):
    """The connection ended before the whole body arrived."""


def fetch_dir() -> Path:
    """Where ``graspbo ycb fetch`` stores the objects by default: ``ycb/`` in the cache
    directory of :func:`graspbo.cache.cache_dir` (``$GRASPBO_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/graspbo``, else ``~/.cache/graspbo``)."""
    return cache_dir() / "ycb"


def default_ycb_dir() -> Path | None:
    """The fetched YCB directory when it holds at least one complete object, else ``None``.

    Completeness is judged by the files being there (a fetch only moves verified files into
    place); ``graspbo ycb list`` checks their hashes.
    """
    root = fetch_dir()
    if any(all((root / file.path).is_file() for file in obj.files) for obj in OBJECTS.values()):
        return root
    return None


@dataclass(frozen=True)
class ObjectStatus:
    """What a YCB directory holds of one object.

    Parameters
    ----------
    obj : YcbObject
        The object.
    verified : int
        Files present with the manifest's sha256.
    missing : tuple of str
        Paths of the files absent.
    modified : tuple of str
        Paths of the files present whose sha256 differs.
    """

    obj: YcbObject
    verified: int
    missing: tuple[str, ...]
    modified: tuple[str, ...]

    @property
    def state(self) -> str:
        """``verified``, ``missing``, ``incomplete`` or ``modified``."""
        if self.modified:
            return "modified"
        if not self.missing:
            return "verified"
        return "missing" if not self.verified else "incomplete"


def object_status(obj: YcbObject, root: Path) -> ObjectStatus:
    """Check every file of ``obj`` in the YCB directory ``root`` against the manifest."""
    missing = tuple(f.path for f in obj.files if not (root / f.path).is_file())
    modified = tuple(f.path for f in obj.files
                     if f.path not in missing and not _verifies(root / f.path, f))
    return ObjectStatus(obj, len(obj.files) - len(missing) - len(modified), missing, modified)


def fetch_object(obj: YcbObject, root: Path, base_url: str, timeout: float = TIMEOUT) -> int:
    """Download the files of ``obj`` (and its source's licence notices) that ``root`` lacks or
    holds modified, verify them and move them into place.

    Parameters
    ----------
    obj : YcbObject
        The object.
    root : Path
        The YCB directory (created when missing).
    base_url : str
        Base URL of the sources (see :data:`graspbo.ycb.manifest.DEFAULT_BASE_URL`).
    timeout : float
        Socket timeout, seconds: how long a connection or a read may wait (default
        :data:`TIMEOUT`).

    Returns
    -------
    int
        Number of files written (0 when everything already verified).

    Raises
    ------
    FetchError
        Unreachable server, an HTTP error, a checksum mismatch, a transfer cut off
        :data:`ATTEMPTS` times, or a destination that cannot be written. Nothing of ``obj`` is
        moved into place then, and the folders the call created are removed again but for
        those holding a cut-off transfer's bytes.
    """
    todo = [f for f in (*obj.source.notices, *obj.files) if not _verifies(root / f.path, f)]
    if not todo:
        return 0
    staging = root / STAGING
    created = _missing_dirs(staging)  # what a failure removes again when it is left empty
    staged: list[tuple[YcbFile, Path]] = []
    try:
        staging.mkdir(parents=True, exist_ok=True)
        for file in todo:
            staged.append((file, _stage(file, obj.source.url(file, base_url), staging,
                                        timeout)))
        for file, path in staged:
            folder = (root / file.path).parent
            created += _missing_dirs(folder)
            folder.mkdir(parents=True, exist_ok=True)
            os.replace(path, root / file.path)
    except OSError as error:
        _discard(staged, created)
        raise FetchError(f"cannot write to {root}: {error.strerror or error}") from None
    except FetchError:
        _discard(staged, created)
        raise
    finally:
        _remove_empty([staging])
    return len(todo)


def _discard(staged: list[tuple[YcbFile, Path]], created: list[Path]) -> None:
    """Remove the ``staged`` files of a failed fetch and the folders it ``created`` that are
    left empty (a staging folder holding a cut-off transfer's bytes stays, and its parents)."""
    for _, path in staged:
        path.unlink(missing_ok=True)
    _remove_empty(created)


def _missing_dirs(path: Path) -> list[Path]:
    """``path`` and those of its ancestors that do not exist yet."""
    missing = []
    while not path.exists() and path != path.parent:
        missing.append(path)
        path = path.parent
    return missing


def _remove_empty(folders: list[Path]) -> None:
    """Remove each of ``folders`` that is an empty directory, the deepest first."""
    for folder in sorted(set(folders), key=lambda path: len(path.parts), reverse=True):
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()


def _stage(file: YcbFile, url: str, staging: Path, timeout: float) -> Path:
    """Download ``url`` into ``staging``, patch and verify it; return the verified file."""
    staged = staging / file.path.replace("/", "__")
    if _verifies(staged, file):
        return staged
    part = staged.with_name(staged.name + ".part")
    for attempt in range(1, ATTEMPTS + 1):
        try:
            _download(url, part, timeout)
            break
        except _Interrupted as error:
            if attempt == ATTEMPTS:
                raise FetchError(f"{url}: transfer cut off {ATTEMPTS} times ({error}); run the "
                                 "command again to resume") from None
            time.sleep(RETRY_PAUSE * attempt)
        except OSError:  # a local write error (network errors are converted): drop the bytes
            part.unlink(missing_ok=True)
            raise
    data = part.read_bytes()
    for pattern, replacement in file.patches:
        data = re.sub(pattern, replacement, data)
    digest = hashlib.sha256(data).hexdigest()
    if digest != file.sha256:
        part.unlink()
        raise FetchError(f"checksum mismatch for {file.path} from {url}: sha256 {digest}, "
                         f"expected {file.sha256}; not saved")
    if file.patches:
        part.write_bytes(data)
    os.replace(part, staged)
    return staged


def _download(url: str, part: Path, timeout: float) -> None:
    """Append the rest of ``url`` to ``part``, asking for the bytes it lacks with a Range."""
    have = part.stat().st_size if part.exists() else 0
    headers = {"User-Agent": f"graspbo/{__version__}"}
    if have:
        headers["Range"] = f"bytes={have}-"
    try:
        response = urllib.request.urlopen(urllib.request.Request(url, headers=headers),
                                          timeout=timeout)
    except urllib.error.HTTPError as error:
        if error.code == 416 and have:  # the part is no prefix of the file: start again
            part.unlink()
            _download(url, part, timeout)
            return
        raise FetchError(f"{url}: HTTP {error.code} {error.reason}") from None
    except (OSError, http.client.HTTPException, ValueError) as error:
        reason = error.reason if isinstance(error, urllib.error.URLError) else error
        raise FetchError(f"cannot reach {url}: {reason}") from None
    with response:
        mode = "ab" if have and response.status == 206 else "wb"
        length = response.headers.get("Content-Length")
        received = 0
        with part.open(mode) as out:
            while True:
                try:
                    chunk = response.read(_CHUNK)
                except (OSError, http.client.HTTPException) as error:
                    raise _Interrupted(str(error) or type(error).__name__) from None
                if not chunk:
                    break
                out.write(chunk)
                received += len(chunk)
            out.flush()
            os.fsync(out.fileno())
    if length is not None and received < int(length):
        raise _Interrupted(f"{received} of {length} bytes")


def _verifies(path: Path, file: YcbFile) -> bool:
    if not path.is_file() or path.stat().st_size != file.size:
        return False
    sha = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest() == file.sha256
