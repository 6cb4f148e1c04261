"""A run's output folder, owned while the run writes it.

A run locks its folder (an advisory lock on DIR/.aresi.lock: a second writer is refused, and a
lock dies with its process, so a crash leaves none behind) and writes every file into a staging
folder inside it (DIR/.incoming-RUNID). Only when the run has something to keep does `commit`
remove the previous run's files and move the new ones in. So:

- a set-up error, or anything that ends a run before its first point, changes nothing on disk (a
  folder the run created is removed again);
- a folder never holds the CSV of one run beside the summary or the plots of another;
- the summary names its run id and the sha256 of the CSV it belongs to.

A staging folder left by a killed run is removed by the next run into the same folder.
"""

from __future__ import annotations

import errno
import fcntl
import os
import shutil
import uuid
from pathlib import Path

from .errors import UserError

LOCK_NAME = ".aresi.lock"
STAGING_PREFIX = ".incoming-"


class OutputError(UserError):
    """An output folder that cannot be used or written; the message names it and the reason."""


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def lock(fd: int, name: str) -> None:
    """An exclusive advisory lock on an open file, or OutputError if another process holds it."""
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EACCES):
            raise OutputError(f"{name}: another run is writing to this folder; wait for it, or choose another "
                              "--out") from None
        raise OutputError(f"{name}: cannot lock the folder ({_reason(exc)})") from None


def make_folder(path, option: str = "--out", error=OutputError) -> Path:
    """The folder a command writes into, created if need be; a path that is a file, or a folder that
    cannot be made, is the user's error (`error`), named with its option."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise error(f"{option} {out}: is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise error(f"{option} {out}: cannot create the folder ({_reason(exc)})") from None
    return out


def lock_folder(path: Path, option: str = "--out") -> int:
    """Lock an existing folder for this process (its .aresi.lock); the descriptor to close to unlock."""
    try:
        fd = os.open(Path(path) / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise OutputError(f"{option} {path}: cannot write there ({_reason(exc)})") from None
    lock(fd, f"{option} {path}")
    return fd


class OutputDir:
    def __init__(self, path, option: str = "--out"):
        self.path = Path(path)
        self.option = option
        self.run_id = uuid.uuid4().hex[:16]
        self.staging: Path | None = None
        self._lock_fd: int | None = None
        self._created: list[Path] = []
        self.committed = False

    def _name(self) -> str:
        return f"{self.option} {self.path}"

    def open(self) -> Path:
        """Create and lock the folder and make the staging folder; the staging folder's path."""
        for p in (self.path, *self.path.parents):
            if p.exists() and not p.is_dir():
                what = "is a file" if p == self.path else f"lies under {p}, which is a file"
                raise OutputError(f"{self._name()}: {what}, not a folder")
        missing = [p for p in (self.path, *self.path.parents) if not p.exists()]
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{self._name()}: cannot write there ({_reason(exc)})") from None
        self._created = missing  # removed again if the run keeps nothing
        try:
            self._lock_fd = lock_folder(self.path, self.option)
        except OutputError:
            self._remove_created()
            raise
        for stale in self.path.glob(STAGING_PREFIX + "*"):  # left by a run that was killed
            shutil.rmtree(stale, ignore_errors=True)
        self.staging = self.path / f"{STAGING_PREFIX}{self.run_id}"
        try:
            self.staging.mkdir()
        except OSError as exc:
            self.close()
            raise OutputError(f"{self._name()}: cannot write there ({_reason(exc)})") from None
        return self.staging

    def commit(self, previous: list[str] = ()) -> list[Path]:
        """Replace the previous run's files by the staged ones; the paths now in the folder.
        previous: file names a run writes here (any found are removed first, as are the files the
        previous summary lists)."""
        staged = sorted(p for p in self.staging.iterdir() if p.is_file())
        old = set(previous) | set(_files_of_previous_summary(self.path))
        try:
            for name in old:
                if "/" not in name and not name.startswith("."):
                    (self.path / name).unlink(missing_ok=True)
            for p in staged:
                os.replace(p, self.path / p.name)
        except OSError as exc:
            raise OutputError(f"{self._name()}: cannot move the results into place ({_reason(exc)}); they are "
                              f"in {self.staging}") from None
        self.staging.rmdir()
        self.staging = None
        self.committed = True
        return [self.path / p.name for p in staged]

    def abort(self) -> None:
        """Drop what was staged: the folder is as it was before the run."""
        if self.staging is not None:
            shutil.rmtree(self.staging, ignore_errors=True)
            self.staging = None

    def close(self) -> None:
        self.abort()
        if self._lock_fd is not None:
            if not self.committed:
                self._remove_created()
            os.close(self._lock_fd)
            self._lock_fd = None

    def _remove_created(self) -> None:
        """The folders this run made, if it leaves them empty."""
        if self._created:
            (self.path / LOCK_NAME).unlink(missing_ok=True)
            for p in self._created:
                try:
                    p.rmdir()
                except OSError:
                    break


def _files_of_previous_summary(path: Path) -> list[str]:
    import json
    try:
        files = json.loads((path / "summary.json").read_text()).get("files", {})
    except (OSError, ValueError, AttributeError):
        return []
    return [str(f) for f in files] if isinstance(files, (dict, list)) else []


__all__ = ["OutputDir", "OutputError", "LOCK_NAME"]
