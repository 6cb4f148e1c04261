"""Runs kept for reuse: with ARESI_RUN_CACHE naming a folder, an in-process run (or an axisymmetric-body
run, or the mu bounds of mu.py) asked for again with the same inputs and the same code is read back
from that folder instead of computed again.

The key is everything the run depends on: the scenario as resolved (its parameters, events, components
and file), the arguments of the call, what the vehicle steps in (ARESI_VEHICLE_STEP), and a digest of
every source and data file of the packages (components, fmus, analysis, orchestrator). A change to any
of them is a new key, so a result is never read back for code or data it did not come from. Runs that
stream to a sink, report progress, keep only their last point or carry their own reference data are
always flown. Several processes may share one folder: each key is computed by one of them while the
others wait for it (a file lock), and every file is written whole before it is renamed into place.

The test suite sets it for its session so that the ascents many tests read are flown once.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import os
import pickle
from pathlib import Path

from ..cosim.errors import InvalidInput

ENV = "ARESI_RUN_CACHE"
_PACKAGES = ("components", "fmus", "analysis", "orchestrator")
_SUFFIXES = {".py", ".toml", ".csv", ".c", ".h"}


def folder() -> Path | None:
    """The cache folder ARESI_RUN_CACHE names, or None (no caching)."""
    value = os.environ.get(ENV, "").strip()
    return Path(value) if value else None


@functools.lru_cache(maxsize=1)
def source_digest() -> str:
    """sha256 over the path and content of every source and data file of the packages."""
    import importlib
    h = hashlib.sha256()
    for pkg in _PACKAGES:
        root = Path(importlib.import_module(f"aresi_cosim.{pkg}").__file__).resolve().parent
        for path in sorted(p for p in root.rglob("*") if p.suffix in _SUFFIXES and p.is_file()):
            h.update(str(path.relative_to(root.parent)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def _key(kind: str, parts) -> str:
    text = json.dumps(parts, sort_keys=True, default=repr)
    return hashlib.sha256(f"{kind}\n{source_digest()}\n{text}".encode()).hexdigest()[:32]


def cached(kind: str, parts, compute):
    """compute(), or its result read back from the cache folder for the same kind, parts and code."""
    root = folder()
    if root is None:
        return compute()
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInput(f"{ENV}={root}: cannot keep runs there ({exc.strerror or exc}); name a folder, or "
                           f"unset {ENV}") from None
    key = _key(kind, parts)
    path = root / f"{kind}-{key}.pickle"
    with open(root / f"{kind}-{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process computing this key: wait for its result
        if path.is_file():
            with open(path, "rb") as f:
                return pickle.load(f)
        result = compute()
        tmp = path.with_suffix(f".{os.getpid()}.part")
        with open(tmp, "wb") as f:
            pickle.dump(result, f, protocol=pickle.HIGHEST_PROTOCOL)
        tmp.replace(path)
        return result
