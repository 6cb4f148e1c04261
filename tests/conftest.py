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

