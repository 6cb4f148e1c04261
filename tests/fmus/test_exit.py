"""The exit of a process that has run our FMUs (docs/fmu_loader.md). pythonfmu 0.7.0 releases its
interpreter state twice when its library goes (at exit or dlclose), the second time through a
pointer to freed memory; the FMU's loader releases it once first, in every host. Checked under
valgrind in a Python process (fmpy) that runs one FMU and exits normally, against a control: the
same FMU with pythonfmu's library as its binary, as pythonfmu builds it, where valgrind must see
the invalid access."""

import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from fmus.loader import INNER_NAME

pytestmark = [pytest.mark.slow,  # FMU runs under valgrind
              pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")]

SCRIPT = """
import sys
from fmpy import simulate_fmu
simulate_fmu(sys.argv[1], stop_time=0.05, step_size=0.01, fmi_type="CoSimulation")
print("exiting")
"""


def without_loader(fmu, dest):
    """The FMU with pythonfmu's own library as binaries/linux64/<id>.so (no loader)."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(dest, "w") as out:
        name = next(n for n in src.namelist() if n.startswith("binaries/linux64/") and not n.endswith(INNER_NAME))
        for item in src.infolist():
            if item.filename == name:
                continue
            data = src.read(item)
            out.writestr(item, data)
            if item.filename.endswith(INNER_NAME):
                out.writestr(name, data)
    return dest


@pytest.mark.parametrize("mode", ["loader", "control"])
def test_the_exit_leaves_pythonfmu_state_released_once(tmp_path, fmu_dir, mode):
    fmu = fmu_dir / "AresiRCS.fmu"
    if mode == "control":
        fmu = without_loader(fmu, tmp_path / "AresiRCS.fmu")
    log = tmp_path / "valgrind.log"
    env = {**os.environ, "PYTHONMALLOC": "malloc"}  # so valgrind sees Python's blocks too
    # The fault is a read of freed memory, which valgrind reports without tracking which bytes are
    # defined; that tracking is a third of its time here and 1,500 reports of CPython's own reads.
    done = subprocess.run(["valgrind", "--error-limit=no", "--undef-value-errors=no", f"--log-file={log}",
                           sys.executable, "-c", SCRIPT, str(fmu)],
                          capture_output=True, text=True, timeout=900, env=env, check=False)
    text = log.read_text()
    assert "ERROR SUMMARY" in text  # valgrind ran the interpreter, not a wrapper script
    assert done.stdout.strip().endswith("exiting"), done.stderr[-2000:]
    assert ("finalizePythonInterpreter" in text) == (mode == "control"), text[-3000:]
    if mode == "loader":
        assert done.returncode == 0, done.stderr[-2000:]
