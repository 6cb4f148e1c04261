"""Safe extraction of untrusted zip archives (SSP and FMU files) into a private folder.

Refused before anything is written: absolute paths, '..' components, symlinks, and
archives larger than a limit once uncompressed (a zip bomb), each naming the archive
and the entry at fault.
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import stat
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

from .errors import InvalidInput

MAX_UNCOMPRESSED_BYTES = 4 << 30  # 4 GiB: far above any FMU here, far below filling a disk


class ArchiveError(InvalidInput):
    pass


def sha256_of(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def check_members(zf: zipfile.ZipFile, label: str, max_bytes: int = MAX_UNCOMPRESSED_BYTES) -> None:
    total = 0
    for info in zf.infolist():
        name = info.filename
        p = PurePosixPath(name.replace("\\", "/"))
        if p.is_absolute() or name.startswith(("/", "\\")) or (len(name) > 1 and name[1] == ":"):
            raise ArchiveError(f"{label}: entry {name!r} has an absolute path; refused")
        if ".." in p.parts:
            raise ArchiveError(f"{label}: entry {name!r} points outside the archive ('..'); refused")
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise ArchiveError(f"{label}: entry {name!r} is a symbolic link; refused")
        total += info.file_size
        if total > max_bytes:
            raise ArchiveError(f"{label}: more than {max_bytes / 2**30:g} GiB uncompressed; refused")


def safe_extract(path: Path, dest: Path, max_bytes: int = MAX_UNCOMPRESSED_BYTES) -> Path:
    path = Path(path)
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise ArchiveError(f"{path}: not a readable zip archive ({exc})") from None
    with zf:
        check_members(zf, str(path), max_bytes)
        zf.extractall(dest)
    return Path(dest)


# Private folders are named aresi-<kind>-<pid>-<random> (every temporary folder of this package,
# fmus/loader's too, which keeps the convention without importing this module). This process removes its own when they
# are closed and at exit; a process that was killed (SIGKILL, a crashed Dask worker) cannot, so
# the next process that makes one removes every folder whose process is gone.
_LIVE: set = set()
_swept = False


class PrivateDir:
    """A private temporary folder (mode 0700), removed by cleanup(), at exit, or after a crash."""

    def __init__(self, kind: str):
        sweep_stale()
        self.name = tempfile.mkdtemp(prefix=f"aresi-{kind}-{os.getpid()}-")
        _LIVE.add(self.name)

    def cleanup(self) -> None:
        shutil.rmtree(self.name, ignore_errors=True)
        _LIVE.discard(self.name)

    def __enter__(self) -> str:
        return self.name

    def __exit__(self, *exc) -> None:
        self.cleanup()


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def sweep_stale(force: bool = False) -> list[str]:
    """Remove the private folders of processes that no longer run (once per process unless forced)."""
    global _swept
    if _swept and not force:
        return []
    _swept = True
    removed = []
    for p in Path(tempfile.gettempdir()).glob("aresi-*-*-*"):
        parts = p.name.split("-")
        if len(parts) < 4 or not parts[2].isdigit() or not p.is_dir():
            continue
        pid = int(parts[2])
        if pid != os.getpid() and not _pid_alive(pid):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(str(p))
    return removed


@atexit.register
def _remove_live() -> None:
    for d in list(_LIVE):
        shutil.rmtree(d, ignore_errors=True)
