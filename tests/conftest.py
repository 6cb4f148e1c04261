import os
import shutil
import tempfile

import pytest

from orchestrator.aresi import export_ssp
from fmus.build import build_all
from orchestrator.aresi import fmu_specs
from orchestrator.aresi.system_fmu import build_system_fmu


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The Ares-I FMUs, the nominal AresI.ssp and AresISystem.fmu, built once per test session into a
    temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    build_all(out, fmu_specs(), quiet=True)
    export_ssp(out / "AresI.ssp", fmu_dir=out)
    build_system_fmu(out)
    return out


# The ascents many tests read are flown once per test session and read back by the others
# (orchestrator/aresi/run_cache.py): the controller makes a fresh folder before the xdist workers
# start, and they inherit it through the environment.
def pytest_configure(config):
    from orchestrator.aresi import run_cache
    if hasattr(config, "workerinput"):
        return  # an xdist worker: the controller's folder is in the inherited environment
    config._aresi_runs = tempfile.mkdtemp(prefix="aresi-test-runs-")
    os.environ[run_cache.ENV] = config._aresi_runs


def pytest_unconfigure(config):
    folder = getattr(config, "_aresi_runs", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
