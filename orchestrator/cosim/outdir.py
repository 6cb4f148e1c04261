"""A run's output folder, owned while the run writes it.

A run locks its folder (an advisory lock on DIR/.aresi.lock: a second writer is refused, and a
lock dies with its process, so a crash leaves none behind) and writes every file into a staging
folder inside it (DIR/.incoming-RUNID). Only when the run has something to keep does `commit`
remove the previous run's files and move the new ones in. So:

- a set-up error, or anything that ends a run before its first point, changes nothing on disk (a
  folder the run created is removed again);
- a folder never holds the CSV of one run beside the summary or the plots of another;
- the summary names its run id and the sha256 of the CSV it belongs to.

Which files are the project's is proven by the folder's marker, DIR/.aresi-run.json: the run id
and the sha256 of every file the last run wrote. A file is removed or replaced only when the
marker lists it and its bytes still have that digest; a file the run would write whose name is
taken by anything else (the user's own file, a file edited since, a summary.json of unknown
origin) refuses the run at set-up, in one line, before anything runs. A summary.json is never
trusted for this: anything can list a name in it.

A staging folder left by a run that was killed (its own marker inside names its run id) is never
removed: the next run into the folder moves it to DIR/incomplete-RUNID, where the user sees it,
and says so.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import stat
import uuid
from pathlib import Path

from .archive import sha256_of
from .errors import UserError

LOCK_NAME = ".aresi.lock"
STAGING_PREFIX = ".incoming-"
MARKER_NAME = ".aresi-run.json"
STAGING_MARKER = ".aresi-staging"
KEPT_PREFIX = "incomplete-"
MARKER_FORMAT = "aresi-cosim output folder 1"


def folder_name(parts) -> str:
    """A folder name made of `parts` (a scenario's name, a swapped FMU's stem, ...) joined by '+' that
    is one name in results/ and nothing else: characters other than letters, digits and . _ -
    become '_' (no separator, newline or control character gets through), a name that begins with
    a dot ('.', '..', a hidden folder) gets a '_' before it, and a name too long for a file system
    (255 bytes) keeps its first 100 bytes and a digest of the whole, so two long names stay two
    folders."""
    name = "+".join(re.sub(r"[^\w.\-]", "_", str(part)) or "_" for part in parts)
    if name.startswith("."):
        name = "_" + name
    data = name.encode("utf-8", "replace")
    if len(data) > 150:
        digest = hashlib.sha256("+".join(map(str, parts)).encode("utf-8", "surrogatepass")).hexdigest()[:16]
        name = f"{data[:100].decode('utf-8', 'ignore')}-{digest}"
    return name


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
    # a folder that is there but cannot be written (read-only, another user's) is said now, not when
    # the first file of a long job fails to land
    probe = out / f".aresi-write-test-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        os.unlink(probe)
    except OSError as exc:
        raise error(f"{option} {out}: cannot write there ({_reason(exc)})") from None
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
        self.notes: list[str] = []  # what the user should know of the folder (a killed run's results)

    def _name(self) -> str:
        return f"{self.option} {self.path}"

    def open(self, writes=()) -> Path:
        """Create and lock the folder and make the staging folder; the staging folder's path.
        writes: the names of the files the run may write, refused at once if the name is taken by a
        file the folder's marker does not prove ours."""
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
        try:
            self._refuse_foreign(writes)
        except OutputError:
            self.close()
            raise
        self._keep_killed_runs()
        self.staging = self.path / f"{STAGING_PREFIX}{self.run_id}"
        try:
            self.staging.mkdir()
            (self.staging / STAGING_MARKER).write_text(self.run_id + "\n")
        except OSError as exc:
            self.close()
            raise OutputError(f"{self._name()}: cannot write there ({_reason(exc)})") from None
        return self.staging

    def _refuse_foreign(self, writes) -> None:
        """OutputError if a file this run writes would replace one the marker does not prove ours."""
        owned = owned_files(self.path)
        for name in writes:
            target = self.path / name
            if os.path.lexists(target) and name not in owned:
                raise OutputError(f"{self._name()}: {name} there was not written by an aresi run (or was changed "
                                  "since); move it away or choose another --out")

    def _keep_killed_runs(self) -> None:
        """Staging folders of runs that were killed, moved where the user finds them."""
        for stale in sorted(self.path.glob(STAGING_PREFIX + "*")):
            run_id = stale.name[len(STAGING_PREFIX):]
            try:
                ours = (stale / STAGING_MARKER).read_text().strip() == run_id
            except OSError:
                ours = False
            if not ours or not stale.is_dir() or stale.is_symlink():
                continue  # not provably a staging folder of ours: left alone
            kept = self.path / f"{KEPT_PREFIX}{run_id}"
            try:
                os.rename(stale, kept)
                (kept / STAGING_MARKER).unlink(missing_ok=True)
            except OSError:
                kept = stale
            self.notes.append(f"a run into {self.path} that was stopped before it finished left its results in "
                              f"{kept}")

    def commit(self) -> list[Path]:
        """Replace the previous run's files by the staged ones and write the folder's marker; the paths
        now in the folder. Only files the marker proves ours (listed, same digest) are removed or
        replaced; if another has taken a staged file's name meanwhile, nothing is replaced and the
        results stay in a visible folder."""
        staging = self.staging
        if staging is None:
            raise OutputError(f"{self._name()}: the results were committed already")
        staged = sorted(p for p in staging.iterdir() if p.is_file() and p.name != STAGING_MARKER)
        owned = owned_files(self.path)
        clash = [p.name for p in staged if os.path.lexists(self.path / p.name) and p.name not in owned]
        if clash:
            kept = self.path / f"{KEPT_PREFIX}{self.run_id}"
            try:
                (staging / STAGING_MARKER).unlink(missing_ok=True)
                os.rename(staging, kept)
                self.staging = None
            except OSError:
                kept = staging
            raise OutputError(f"{self._name()}: {clash[0]} there was not written by an aresi run; the results are "
                              f"in {kept}")
        digests = {p.name: sha256_of(p) for p in staged}
        try:
            for name in owned - set(digests):  # the previous run's files, as it wrote them
                (self.path / name).unlink(missing_ok=True)
            for p in staged:
                os.replace(p, self.path / p.name)
            _write_marker(self.path, self.run_id, digests)
        except OSError as exc:
            raise OutputError(f"{self._name()}: cannot move the results into place ({_reason(exc)}); they are "
                              f"in {staging}") from None
        (staging / STAGING_MARKER).unlink(missing_ok=True)
        staging.rmdir()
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


def _write_marker(folder: Path, run_id: str, digests: dict) -> None:
    tmp = folder / f"{MARKER_NAME}.{run_id}"
    tmp.write_text(json.dumps({"format": MARKER_FORMAT, "run_id": run_id, "files": digests}, indent=1) + "\n")
    os.replace(tmp, folder / MARKER_NAME)


def adopt(folder: Path, name: str) -> None:
    """Record in the folder's marker a file a command of ours wrote there after the run (the report)."""
    try:
        marker = json.loads((Path(folder) / MARKER_NAME).read_text())
    except (OSError, ValueError):
        marker = None
    ok = isinstance(marker, dict) and marker.get("format") == MARKER_FORMAT and isinstance(marker.get("files"), dict)
    owned = {n: marker["files"][n] for n in owned_files(folder)} if ok else {}
    owned[name] = sha256_of(Path(folder) / name)
    _write_marker(Path(folder), marker["run_id"] if ok and isinstance(marker.get("run_id"), str) else "adopted", owned)


def owned_files(folder: Path) -> set:
    """The names of the files in `folder` that its marker proves a run of ours wrote: listed in the
    marker, a regular file (not a link), and its bytes of the digest the marker records."""
    try:
        marker = json.loads((Path(folder) / MARKER_NAME).read_text())
    except (OSError, ValueError):
        return set()
    files = marker.get("files") if isinstance(marker, dict) and marker.get("format") == MARKER_FORMAT else None
    if not isinstance(files, dict):
        return set()
    owned = set()
    for name, digest in files.items():
        if not isinstance(name, str) or not isinstance(digest, str) or "/" in name or name.startswith(".") \
                or name in ("", "..") or "\0" in name:
            continue
        p = Path(folder) / name
        try:
            if stat.S_ISREG(os.lstat(p).st_mode) and sha256_of(p) == digest:
                owned.add(name)
        except OSError:
            continue
    return owned


__all__ = ["OutputDir", "OutputError", "LOCK_NAME", "MARKER_NAME", "adopt", "owned_files"]
