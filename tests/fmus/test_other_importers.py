"""Our FMUs in importers other than our own master: fmu-manipulation-toolbox's checker, the ecos
co-simulation engine (ecospy) on AresI.ssp, and fmpy hosts on other CPython versions."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import fmu_specs
from aresi_cosim.orchestrator.cosim.system import System

from .c_host import find_python

NAMES = [spec.fmu_name for spec in fmu_specs()]
ROLE_FMUS = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex"]
STATE = ["altitude", "v_rel", "q1", "q2", "q3", "q4", "r_eci_x", "r_eci_y", "r_eci_z"]


# fmu-manipulation-toolbox's own command, run on each FMU in turn in one interpreter (starting it
# costs more than a check): each FMU's output and exit status are told apart by marks.
FMUTOOL = """
import sys
from fmu_manipulation_toolbox.cli.fmutool import fmutool
for path in sys.argv[1:]:
    for stream in (sys.stdout, sys.stderr):
        print("=== FMU " + path, file=stream, flush=True)
    sys.argv = ["fmutool", "-input", path, "-check"]
    try:
        fmutool()
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else 1
    print("=== EXIT " + str(code), flush=True)
"""


def fmutool_check(fmus: list[Path]) -> dict:
    """{fmu: (exit status of fmutool -check, its output)} for each FMU."""
    done = subprocess.run([sys.executable, "-c", FMUTOOL, *map(str, fmus)], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    parts: dict = {str(f): ["", None] for f in fmus}
    for stream in (done.stdout, done.stderr):
        for chunk in stream.split("=== FMU ")[1:]:
            path, _, text = chunk.partition("\n")
            exit_at = text.rfind("=== EXIT ")
            if exit_at >= 0:
                parts[path][1] = int(text[exit_at + 9:].split()[0])
                text = text[:exit_at]
            parts[path][0] += text
    return {Path(p): (code, text) for p, (text, code) in parts.items()}


@pytest.fixture(scope="module")
def checked(fmu_dir, tmp_path_factory):
    """Every FMU we build and the system FMU checked, with the control: an RCS FMU whose description
    names two variables alike, a semantic error to the checker."""
    bad = tmp_path_factory.mktemp("broken") / "AresiRCS.fmu"
    with zipfile.ZipFile(fmu_dir / "AresiRCS.fmu") as src, zipfile.ZipFile(bad, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'name="T_rcs"', b'name="T_max"')
            dst.writestr(item, data)
    return fmutool_check([*(fmu_dir / f"{n}.fmu" for n in [*NAMES, "AresISystem"]),
                          *(fmu_dir / "fmi3" / f"{n}.fmu" for n in [*NAMES, "AresISystem"]), bad]), bad


@pytest.mark.parametrize("name", [*NAMES, "AresISystem"])
def test_fmu_manipulation_toolbox_checker_finds_nothing(fmu_dir, checked, name):
    code, text = checked[0][fmu_dir / f"{name}.fmu"]
    assert code == 0, text[-2000:]
    assert "compliant with FMI-2.0" in text and "No semantic error" in text, text[-2000:]


@pytest.mark.parametrize("name", [*NAMES, "AresISystem"])
def test_the_checker_finds_nothing_in_the_fmi3_fmus(fmu_dir, checked, name):
    code, text = checked[0][fmu_dir / "fmi3" / f"{name}.fmu"]
    assert code == 0, text[-2000:]
    assert "compliant with FMI-3.0" in text and "No semantic error against the FMI-3 standard" in text, text[-2000:]


def test_the_checker_does_find_a_broken_description(checked):
    """The control, checked in the same interpreter as the others."""
    results, bad = checked
    code, text = results[bad]
    assert code != 0 and "T_max" in text, text[-2000:]


ECOS = """
import json, sys
from ecospy import EcosSimulation
sim = EcosSimulation(step_size=0.01, ssp_path=sys.argv[1])
sim.init()
sim.step(int(sys.argv[2]))
print(json.dumps({"time": sim.get_time(), **{n: sim.get_real("vehicle::" + n) for n in sys.argv[3].split(",")}}))
sim.terminate()
sim.free()
"""


@pytest.mark.slow  # another importer: ecos flies 20 s of the SSP
def test_ecos_runs_the_exported_ssp_and_agrees_with_our_jacobi_run(fmu_dir):
    """20 s (vertical rise, roll maneuver, pitch-over) of AresI.ssp in ecos, in a process of its own
    that must exit 0, against our master on the same SSP. ecos moves values between FMUs after each
    step, as libcosim does, and is held to the bounds of the libcosim comparison (0.5 ft in altitude,
    0.1 ft/s, 1e-3 in the quaternion, 1 ft in position)."""
    try:
        import ecospy  # noqa: F401
    except (ImportError, OSError) as exc:  # OSError: its engine needs libtbb.so.12 (Debian's libtbb12)
        pytest.skip(f"ecospy cannot be loaded here: {exc}")
    ssp = fmu_dir / "AresI.ssp"
    done = subprocess.run([sys.executable, "-c", ECOS, str(ssp), "2000", ",".join(STATE)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    theirs = json.loads(done.stdout.strip().splitlines()[-1])
    assert abs(theirs["time"] - 20.0) < 1e-9
    with System.from_ssp(ssp) as s:
        ours = s.simulate(20.0, record={"vehicle": STATE})
    fin = {k.split(".")[1]: float(v[-1]) for k, v in ours.columns.items()}
    assert fin["altitude"] > 3000.0
    assert abs(theirs["altitude"] - fin["altitude"]) < 0.5
    assert abs(theirs["v_rel"] - fin["v_rel"]) < 0.1
    for k in ("q1", "q2", "q3", "q4"):
        assert abs(theirs[k] - fin[k]) < 1e-3
    for k in ("r_eci_x", "r_eci_y", "r_eci_z"):
        assert abs(theirs[k] - fin[k]) < 1.0


FMPY_RUN = """
import json, sys
from fmpy import read_model_description, simulate_fmu
out = {}
for path in sys.argv[1:]:
    md = read_model_description(path)
    names = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    r = simulate_fmu(path, stop_time=0.5, step_size=0.01, output=names, fmi_type="CoSimulation")
    out[md.modelName] = {n: float(r[n][-1]) for n in names}
print(json.dumps({"python": sys.version.split()[0], "values": out}))
"""


def host_venv(version: str) -> Path:
    """A venv of CPython `version` with fmpy, numpy and scipy, made once per machine."""
    exe = find_python(version)
    if exe is None:
        pytest.skip(f"no python{version} on this machine")
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "aresi-cosim" / f"test-host-{version}"
    py = cache / "bin" / "python"
    if not (cache / ".complete").exists():
        subprocess.run([exe, "-m", "venv", "--clear", str(cache)], check=True, capture_output=True)
        # --no-compile: byte-compiling every module of scipy is a third of the install's CPU; the run
        # below compiles only what it imports
        pip = subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                              "--no-compile", "fmpy", "numpy", "scipy"], capture_output=True, text=True, timeout=900)
        if pip.returncode != 0:
            pytest.skip(f"cannot install fmpy, numpy and scipy for python{version}: {pip.stderr.strip()[-300:]}")
        (cache / ".complete").write_text("fmpy numpy scipy\n")
    return py


@pytest.fixture(scope="module")
def reference(fmu_dir):
    done = subprocess.run([sys.executable, "-c", FMPY_RUN, *(str(fmu_dir / f"{n}.fmu") for n in ROLE_FMUS)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.splitlines()[-1])["values"]


@pytest.mark.slow  # another importer: fmpy in a venv of another CPython
@pytest.mark.parametrize("version", ["3.12", "3.13"])
def test_an_fmpy_host_on_another_python_runs_the_five_fmus_alike(fmu_dir, reference, version):
    """A Python host of another minor version: the loader uses the host's own interpreter (it never
    starts a second one), the FMUs' code runs on it, and every output after 0.5 s agrees with the
    3.11 run to 1e-9 (numpy builds may differ in the last bits)."""
    py = host_venv(version)
    done = subprocess.run([str(py), "-c", FMPY_RUN, *(str(fmu_dir / f"{n}.fmu") for n in ROLE_FMUS)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    got = json.loads(done.stdout.splitlines()[-1])
    assert got["python"].startswith(version)
    for model, values in reference.items():
        for n, x in values.items():
            np.testing.assert_allclose(got["values"][model][n], x, rtol=1e-9, atol=1e-12, err_msg=f"{model}.{n}")
