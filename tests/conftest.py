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

