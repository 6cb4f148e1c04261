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

A kept run is data only, never code: an .npz archive (read with allow_pickle=False) of its numeric
arrays and one JSON tree of everything else, whose objects may be only the result classes (the
system's Results and those registered with kept()). A file that does not read back as such
(damaged, empty, cut short, written by anyone else) is computed again, said in one line on stderr,
and replaced.

The test suite sets it for its session so that the ascents many tests read are flown once.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import os
import sys
import zipfile
from pathlib import Path

import numpy as np

from ...cosim.errors import InvalidInput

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
    path = root / f"{kind}-{key}.npz"
    with open(root / f"{kind}-{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another process computing this key: wait for its result
        if path.exists():
            try:
                return read(path)
            except Unreadable as exc:
                print(f"{ENV}: {path} is not a run this cache wrote ({exc}); computing it again", file=sys.stderr)
        result = compute()
        try:
            tree, arrays = _encode(result, [])
        except Unreadable:  # a result holding more than data: computed each time, never kept
            return result
        tmp = path.with_suffix(f".{os.getpid()}.part")
        with open(tmp, "wb") as f:
            np.savez(f, tree=np.frombuffer(json.dumps(tree).encode(), np.uint8), **{f"a{i}": a for i, a in
                                                                                   enumerate(arrays)})
        tmp.replace(path)
        return result


class Unreadable(ValueError):
    """A kept file that is not data this cache wrote, or a value it cannot keep as data."""


_KEPT: dict = {}  # class name -> class, of the result classes that registered with kept()


def kept(cls):
    """Class decorator: objects of `cls` may be kept, rebuilt from their attributes. The result classes
    register themselves, so that this module depends on none of the modules that use it."""
    _KEPT[cls.__name__] = cls
    return cls


def _classes() -> dict:
    """The only objects a kept file may hold: the result classes, rebuilt from their attributes."""
    from ...cosim.system import Results
    return {"Results": Results, **_KEPT}


def _encode(x, arrays: list):
    """(a JSON tree, the numeric arrays it refers to by index); Unreadable for anything else."""
    if x is None or isinstance(x, (bool, int, float, str)):
        return x, arrays
    if isinstance(x, np.generic):
        return _encode(x.item(), arrays)
    if isinstance(x, np.ndarray):
        if x.dtype.kind in "biuf":
            arrays.append(np.ascontiguousarray(x))
            return {"A": len(arrays) - 1}, arrays
        if x.dtype.kind == "O" and x.ndim == 1 and all(v is None or type(v) is str for v in x):
            return {"S": list(x)}, arrays  # a String column
        raise Unreadable(f"an array of {x.dtype}")
    if isinstance(x, (list, tuple)):
        return {"L" if isinstance(x, list) else "T": [_encode(v, arrays)[0] for v in x]}, arrays
    if isinstance(x, dict):
        return {"D": [[_encode(k, arrays)[0], _encode(v, arrays)[0]] for k, v in x.items()]}, arrays
    name = type(x).__name__
    if _classes().get(name) is type(x):
        return {"O": name, "attrs": _encode(vars(x), arrays)[0]}, arrays
    raise Unreadable(f"a {name}")


def read(path: Path):
    """The value kept in path, rebuilt as data only; Unreadable saying why it is not one."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        tree = json.loads(arrays.pop("tree").tobytes().decode())
        return _decode(tree, arrays)
    except Unreadable:
        raise
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, UnicodeDecodeError, RecursionError) as exc:
        raise Unreadable(f"{type(exc).__name__}: {exc}") from None


def _decode(t, arrays: dict):
    if t is None or isinstance(t, (bool, int, float, str)):
        return t
    if not isinstance(t, dict) or not (len(t) == 1 or (len(t) == 2 and "O" in t and "attrs" in t)):
        raise Unreadable(f"an unexpected node {str(t)[:40]!r}")
    tag, body = ("O", t["O"]) if "O" in t else next(iter(t.items()))
    if tag == "A" and type(body) is int and f"a{body}" in arrays:
        return arrays[f"a{body}"]
    if tag == "S" and isinstance(body, list) and all(v is None or isinstance(v, str) for v in body):
        out = np.empty(len(body), object)
        out[:] = body
        return out
    if tag in ("L", "T") and isinstance(body, list):
        items = [_decode(v, arrays) for v in body]
        return items if tag == "L" else tuple(items)
    if tag == "D" and isinstance(body, list) and all(isinstance(kv, list) and len(kv) == 2 for kv in body):
        out = {}
        for k, v in body:
            k = _decode(k, arrays)
            if not isinstance(k, (str, int, float, bool, tuple, type(None))):
                raise Unreadable("a key that is not a plain value")
            out[k] = _decode(v, arrays)
        return out
    if tag == "O" and body in _classes() and isinstance(t.get("attrs"), dict):
        attrs = _decode(t["attrs"], arrays)
        if not isinstance(attrs, dict) or not all(isinstance(k, str) for k in attrs):
            raise Unreadable(f"the attributes of a {body}")
        obj = object.__new__(_classes()[body])
        obj.__dict__.update(attrs)
        return obj
    raise Unreadable(f"an unexpected node {tag!r}")
