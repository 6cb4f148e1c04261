import pytest

from orchestrator.fmu_build import build_all


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The five FMUs, built once per test session into a temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    build_all(out, quiet=True)
    return out
