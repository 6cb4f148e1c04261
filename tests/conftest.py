import os
import shutil
import sys
import tempfile

# Bytecode caches are written even where PYTHONDONTWRITEBYTECODE is set (container images often set
# it): without them every xdist worker and every process the tests start (CLI runs, Dask workers,
# FMU hosts) compiles the package again, and pytest rewrites the asserts of every test module again.
# The caches go where Python puts them, the __pycache__ folders git ignores. Set before the imports
# below, and in the environment the workers and subprocesses inherit.
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

import pytest  # noqa: E402


class _BareNames:
    """The checkout's folders are on sys.path while the tests run from it, so a bare `import
    components` (or a module named so by a string) would load our files a second time under another
    name, and fail for every user of the wheel: refused here, so that a test meets it."""

    BARE = {"components", "fmus", "analysis", "orchestrator"}

    @classmethod
    def find_spec(cls, fullname, path=None, target=None):
        if fullname.partition(".")[0] in cls.BARE:
            raise ModuleNotFoundError(f"No module named {fullname!r}: ours is aresi_cosim.{fullname}")
        return None


sys.meta_path.insert(0, _BareNames)

from aresi_cosim.orchestrator.aresi import export_ssp  # noqa: E402
from aresi_cosim.fmus.build import build_all  # noqa: E402
from aresi_cosim.orchestrator.aresi import fmu_specs  # noqa: E402
from aresi_cosim.orchestrator.aresi.exports.system_fmu import build_system_fmu  # noqa: E402


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The Ares-I FMUs, the nominal AresI.ssp and AresISystem.fmu, built once per test session into a
    temporary folder."""
    out = tmp_path_factory.mktemp("fmus")
    build_all(out, fmu_specs(), quiet=True)
    export_ssp(out / "AresI.ssp", fmu_dir=out)
    build_system_fmu(out)
    return out


@pytest.fixture(scope="session")
def host(tmp_path_factory):
    """The C host of the tests (tests/fmus/hosts: no Python in it), compiled once per session."""
    from tests.fmus.c_host import compile_host
    return compile_host(tmp_path_factory.mktemp("host"))


@pytest.fixture(scope="session")
def host3(tmp_path_factory):
    """The FMI 3.0 C host of the tests (tests/fmus/hosts/fmi3_host.c), compiled once per session."""
    from tests.fmus.c_host import compile_host
    return compile_host(tmp_path_factory.mktemp("host3"), fmi=3)


@pytest.fixture(scope="session", params=[2, 3], ids=["fmi2", "fmi3"])
def any_host(request, host, host3):
    """Each C host in turn, with the FMUs of its version: a misuse case runs on the FMI 2.0 FMUs in the
    FMI 2.0 host and on their FMI 3.0 twins in the FMI 3.0 host."""
    from tests.fmus.c_host import Host
    return Host(host if request.param == 2 else host3, request.param)


ROLE_FMUS = ("AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex")


@pytest.fixture(scope="session")
def roles(fmu_dir, tmp_path_factory):
    """The five role FMUs unpacked once per session, for the C host (read, never written)."""
    from tests.fmus.c_host import unpack
    root = tmp_path_factory.mktemp("roles")
    return {n: unpack(fmu_dir / f"{n}.fmu", root / n) for n in ROLE_FMUS}


@pytest.fixture(scope="session")
def any_roles(any_host, fmu_dir, tmp_path_factory):
    """The five role FMUs of any_host's version, unpacked once per session (read, never written)."""
    from tests.fmus.c_host import unpack
    root = tmp_path_factory.mktemp(f"roles{any_host.fmi}")
    return {n: unpack(any_host.fmu(fmu_dir, n), root / n) for n in ROLE_FMUS}


# The ascents many tests read are flown once per test session and read back by the others
# (orchestrator/aresi/runs/run_cache.py): the controller makes a fresh folder before the xdist workers
# start, and they inherit it through the environment.
def pytest_configure(config):
    from aresi_cosim.orchestrator.aresi.runs import run_cache
    if hasattr(config, "workerinput"):
        return  # an xdist worker: the controller's folder is in the inherited environment
    config._aresi_runs = tempfile.mkdtemp(prefix="aresi-test-runs-")
    os.environ[run_cache.ENV] = config._aresi_runs
    config._aresi_checkout_fmus = _checkout_fmus()


# The tests build and run FMUs in folders of their own: one that writes into the checkout's fmus/
# (a command run without --fmu-dir) would replace what the user built, and is failed here.
CHECKOUT_FMUS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fmus")


def _checkout_fmus() -> dict:
    import glob
    files = [*glob.glob(os.path.join(CHECKOUT_FMUS, "*.fmu")), *glob.glob(os.path.join(CHECKOUT_FMUS, "*.ssp"))]
    return {p: (st.st_size, st.st_mtime_ns) for p in files if (st := os.stat(p))}


def pytest_sessionfinish(session, exitstatus):
    before = getattr(session.config, "_aresi_checkout_fmus", None)
    if before is None:
        return
    after = _checkout_fmus()
    changed = sorted(os.path.basename(p) for p in before.keys() | after.keys() if before.get(p) != after.get(p))
    if changed:
        writer = session.config.get_terminal_writer()
        writer.line()
        writer.line(
            f"the tests wrote into the checkout's fmus/ (give such a command --fmu-dir): {', '.join(changed)}", red=True)
        if session.exitstatus == 0:
            session.exitstatus = 1


def pytest_unconfigure(config):
    folder = getattr(config, "_aresi_runs", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
