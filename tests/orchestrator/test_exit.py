"""The exit of a process that has run our FMUs (docs/decisions.md 31). pythonfmu 0.7.0 releases its
interpreter state twice when the process exits, the second time through a pointer to freed memory;
the FMU backend releases it once first, from an atexit hook (orchestrator/pythonfmu_exit.py).
Checked under valgrind in a subprocess that runs one FMU and exits normally: the control run
unregisters the hook, so only pythonfmu's own exit path is left, and valgrind must see the invalid
access there and not in the real run."""

import os
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")

SCRIPT = """
import atexit
import sys
from pathlib import Path
from orchestrator.backends import fmu as backend
from orchestrator.pythonfmu_exit import release_interpreter_state
s = backend.FmuSlave(Path(sys.argv[1]), "rcs")
s.initialize(0.0)
s.step(0.0, 0.01)
s.close()
if sys.argv[2] == "control":
    atexit.unregister(release_interpreter_state)
else:
    assert release_interpreter_state() == 1  # the one pythonfmu library mapped (called twice: harmless)
print("exiting")
"""


@pytest.mark.parametrize("mode", ["real", "control"])
def test_the_exit_leaves_pythonfmu_state_released_once(tmp_path, fmu_dir, mode):
    log = tmp_path / "valgrind.log"
    env = {**os.environ, "PYTHONMALLOC": "malloc"}  # so valgrind sees Python's blocks too
    done = subprocess.run(["valgrind", "--error-limit=no", f"--log-file={log}", sys.executable, "-c", SCRIPT,
                           str(fmu_dir / "AresiRCS.fmu"), mode],
                          capture_output=True, text=True, timeout=900, env=env, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip().endswith("exiting")
    text = log.read_text()
    assert "ERROR SUMMARY" in text  # valgrind ran the interpreter, not a wrapper script
    assert ("finalizePythonInterpreter" in text) == (mode == "control"), text[-3000:]


def test_the_library_libcosim_keeps_is_found_after_its_folder_is_gone(fmu_dir):
    """libcosim loads the five FMUs itself, removes its extraction folder and unloads all but one
    library before its run returns. The one it keeps is mapped as "(deleted)" and must still be
    found, under its loaded name, and released. (Under valgrind this process then exits with no
    access in finalizePythonInterpreter; that check took almost 4 min inside the suite, so it is
    not run here: docs/decisions.md 31.)"""
    pytest.importorskip("libcosimpy")
    code = (
        "import sys\n"
        "from orchestrator import libcosim_run, pythonfmu_exit\n"
        "assert libcosim_run.main([sys.argv[1], '--stop-time', '0.05', '--get', 'vehicle.altitude']) == 0\n"
        "gone = [p for p in open('/proc/self/maps').read().split() if p == '(deleted)']\n"
        "print('released', pythonfmu_exit.release_interpreter_state(), 'deleted', len(gone))\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(fmu_dir / "AresI.ssp")], capture_output=True, text=True,
                          timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    words = done.stdout.split()
    assert words[-4] == "released" and int(words[-3]) >= 1, done.stdout
    assert int(words[-1]) >= 1  # the situation this is about: a mapping whose file is gone
