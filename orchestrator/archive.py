"""Safe extraction of untrusted zip archives (SSP and FMU files) into a private folder.

Refused before anything is written: absolute paths, '..' components, symlinks, and
archives larger than a limit once uncompressed (a zip bomb), each naming the archive
and the entry at fault.
"""

from __future__ import annotations

import stat
import zipfile
from pathlib import Path, PurePosixPath

MAX_UNCOMPRESSED_BYTES = 4 << 30  # 4 GiB: far above any FMU here, far below filling a disk


class ArchiveError(ValueError):
    pass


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
