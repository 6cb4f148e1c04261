import pytest

from orchestrator.aresi import export_ssp
from orchestrator.fmu_build import build_all


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The Ares-I FMUs and the nominal AresI.ssp, built once per test session into a temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    build_all(out, quiet=True)
    export_ssp(out / "AresI.ssp", fmu_dir=out)
    return out


# The end of the test process. pythonfmu 0.7.0's export library runs Python inside this interpreter
# and has known reference-counting bugs (fmu_build.py and fmus/base.py work around two). Its C-level
# teardown after the interpreter has finalized once corrupted the heap after a passing run ("321
# passed", then "free(): corrupted unsorted chunks" and exit status 134: CI failed on nothing the
# tests check). So once pytest has reported, the exit handlers run while the interpreter is whole
# (FMU instances freed, private folders removed: the atexit hooks of orchestrator) and the process
# ends with pytest's own status, skipping that teardown. Failures and crashes during the tests are
# reported as before; only the teardown after the summary is skipped.
_EXIT_STATUS = {}


def pytest_sessionfinish(session, exitstatus):
    _EXIT_STATUS["status"] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    import atexit
    import os
    import sys

    if "status" not in _EXIT_STATUS or os.environ.get("ARESI_TEST_NORMAL_EXIT"):
        return
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(_EXIT_STATUS["status"])
