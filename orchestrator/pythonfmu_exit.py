"""Release pythonfmu's interpreter state once before the process exits (docs/decisions.md 31).

pythonfmu 0.7.0 keeps that state in a static shared_ptr which a process's exit releases twice: the
static's destructor frees it, then the library's destructor function (onLibraryUnload ->
finalizePythonInterpreter) assigns nullptr to the destroyed pointer and releases it again, writing
into freed memory. Calling the exported finalizePythonInterpreter first leaves the pointer null, so
both later releases do nothing; in a Python host the state's destructor only joins a thread that
has already ended. This covers every pythonfmu library mapped into the process, whichever importer
loaded it (fmpy for our master, libcosim in orchestrator.libcosim_run).
"""

from __future__ import annotations

import ctypes
import os


def mapped_libraries() -> list[str]:
    """Paths of the shared objects mapped into this process (Linux; empty elsewhere)."""
    paths = set()
    try:
        with open("/proc/self/maps") as f:
            for line in f:
                fields = line.split(None, 5)  # address perms offset dev inode [path]
                if len(fields) == 6:
                    # a library whose file is gone (libcosim removes its extraction) is still loaded
                    # under its original name, which is what dlopen with RTLD_NOLOAD matches
                    paths.add(fields[5].strip().removesuffix(" (deleted)"))
    except OSError:
        return []
    return sorted(p for p in paths if p.startswith("/") and ".so" in os.path.basename(p))


def release_interpreter_state() -> int:
    """Call finalizePythonInterpreter of every mapped FMU library that exports it; the number called."""
    called = 0
    for path in mapped_libraries():
        try:
            lib = ctypes.CDLL(path, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)  # already loaded: no new load
        except OSError:
            continue
        fn = getattr(lib, "finalizePythonInterpreter", None)
        if fn is None or getattr(lib, "fmi2Instantiate", None) is None:
            continue
        fn.restype = None
        fn.argtypes = []
        fn()
        called += 1
    return called
