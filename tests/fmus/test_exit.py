"""The exit of a process that has run our FMUs (docs/fmu_loader.md). pythonfmu 0.7.0 releases its
interpreter state twice when its library goes (at exit or dlclose), the second time through a
pointer to freed memory; the FMU's loader releases it once first, in every host. Checked under
valgrind in a Python process that runs one FMU through its fmi2 functions with ctypes, in fmpy's
order of calls (instantiate, set up, initialise, step, terminate, free, then unload the library),
and exits normally; against a control: the same FMU with pythonfmu's library as its binary, as
pythonfmu builds it, where valgrind must see the invalid access. The host imports nothing beyond
ctypes: fmpy's own imports (numpy among them) were half of the time under valgrind and none of
what is checked. fmpy hosts run the FMUs and exit in tests/fmus/test_other_importers.py."""

import os
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

from aresi_cosim.fmus.loader import INNER_NAME

pytestmark = [pytest.mark.slow,  # FMU runs under valgrind
              pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")]

HOST = r"""
import ctypes, re, sys, _ctypes
from pathlib import Path

unpacked, model_id = Path(sys.argv[1]), sys.argv[2]
guid = re.search(r'\sguid="([^"]*)"', (unpacked / "modelDescription.xml").read_text()).group(1)
lib = ctypes.CDLL(str(unpacked / "binaries" / "linux64" / f"{model_id}.so"))
libc = ctypes.CDLL(None)
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOC = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", ctypes.c_void_p), ("componentEnvironment", ctypes.c_void_p)]


@LOGGER
def logger(env, name, status, category, message):
    print(f"[{status}] {message.decode(errors='replace')}")


callbacks = Callbacks(logger, ctypes.cast(libc.calloc, ALLOC), ctypes.cast(libc.free, FREE), None, None)
lib.fmi2Instantiate.restype = ctypes.c_void_p
lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                ctypes.POINTER(Callbacks), ctypes.c_int, ctypes.c_int]
lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int,
                                    ctypes.c_double]
lib.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
for name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2FreeInstance"):
    getattr(lib, name).argtypes = [ctypes.c_void_p]
c = lib.fmi2Instantiate(b"rcs", 1, guid.encode(), (unpacked / "resources").as_uri().encode(),
                        ctypes.byref(callbacks), 0, 0)
assert c, "fmi2Instantiate returned NULL"
assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
assert lib.fmi2EnterInitializationMode(c) == 0
assert lib.fmi2ExitInitializationMode(c) == 0
for k in range(5):
    assert lib.fmi2DoStep(c, k * 0.01, 0.01, 1) == 0, f"fmi2DoStep {k}"
assert lib.fmi2Terminate(c) == 0
lib.fmi2FreeInstance(c)
_ctypes.dlclose(lib._handle)  # fmpy unloads the library after fmi2FreeInstance
print("exiting")
"""


def unpacked(fmu, dest, mode):
    """The FMU unpacked into dest; for the control, pythonfmu's own library as binaries/linux64/<id>.so
    (no loader)."""
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(dest)
    model_id = re.search(r'modelIdentifier="([^"]*)"', (dest / "modelDescription.xml").read_text()).group(1)
    binaries = dest / "binaries" / "linux64"
    if mode == "control":
        shutil.copyfile(binaries / INNER_NAME, binaries / f"{model_id}.so")
    for p in binaries.iterdir():
        p.chmod(0o755)
    return model_id


@pytest.mark.parametrize("mode", ["loader", "control"])
def test_the_exit_leaves_pythonfmu_state_released_once(tmp_path, fmu_dir, mode):
    model_id = unpacked(fmu_dir / "AresiRCS.fmu", tmp_path / "fmu", mode)
    log = tmp_path / "valgrind.log"
    env = {**os.environ, "PYTHONMALLOC": "malloc"}  # so valgrind sees Python's blocks too
    # The fault is a read of freed memory, which valgrind reports without tracking which bytes are
    # defined; that tracking is a third of its time here and 1,500 reports of CPython's own reads.
    done = subprocess.run(["valgrind", "--error-limit=no", "--undef-value-errors=no", f"--log-file={log}",
                           sys.executable, "-c", HOST, str(tmp_path / "fmu"), model_id],
                          capture_output=True, text=True, timeout=900, env=env, check=False)
    text = log.read_text()
    assert "ERROR SUMMARY" in text  # valgrind ran the interpreter, not a wrapper script
    assert done.stdout.strip().endswith("exiting"), done.stderr[-2000:]
    assert ("finalizePythonInterpreter" in text) == (mode == "control"), text[-3000:]
    if mode == "loader":
        assert done.returncode == 0, done.stderr[-2000:]
