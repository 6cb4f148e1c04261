#!/usr/bin/env python3
"""Which FMI hosts load, step and cleanly exit with which of our FMUs: a Markdown table.

Usage: python3 tools/host_matrix.py [--fmu-dir fmus] [--steps 50]

Hosts: a C host with no Python in it, started with an empty environment (tests/fmus/hosts); fmpy on
this Python and on CPython 3.12 and 3.13 (the test suite's venvs, made by its first run); libcosim
and ecos on AresI.ssp (one process each for the five role FMUs together). Each cell is
load/step/exit: the instantiation succeeded, the steps returned fmi2OK, the process exited with 0.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.fmus.c_host import compile_host, run_host, unpack  # noqa: E402

FMUS = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex", "AresiRollDriftController",
        "AresiRCSPulsed", "AresiRCSDegraded", "AresISystem"]
ROLES = FMUS[:5]

FMPY = """
import sys
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
path, steps = sys.argv[1], int(sys.argv[2])
md = read_model_description(path)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="x")
fmu.instantiate()
print("load", flush=True)
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
for k in range(steps):
    fmu.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
print("step", flush=True)
fmu.terminate()
fmu.freeInstance()
fmu.freeLibrary()
"""

LIBCOSIM = """
import sys
from libcosimpy.CosimExecution import CosimExecution
ex = CosimExecution.from_ssp_file(sys.argv[1])
print("load", flush=True)
assert ex.simulate_until(int(round(int(sys.argv[2]) * 0.01 * 1e9)))
print("step", flush=True)
"""

ECOS = """
import sys
from ecospy import EcosSimulation
sim = EcosSimulation(step_size=0.01, ssp_path=sys.argv[1])
sim.init()
print("load", flush=True)
sim.step(int(sys.argv[2]))
print("step", flush=True)
sim.terminate()
sim.free()
"""


def cell(load: bool, step: bool, exit0: bool) -> str:
    return "/".join("yes" if x else "NO" for x in (load, step, exit0))


def python_host(python: str, script: str, target: Path, steps: int) -> str:
    try:
        done = subprocess.run([python, "-c", script, str(target), str(steps)], capture_output=True, text=True,
                              timeout=600)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"not run ({exc.__class__.__name__})"
    words = done.stdout.split()
    return cell("load" in words, "step" in words, done.returncode == 0)


def c_host(exe: Path, fmu: Path, tmp: Path, steps: int) -> str:
    u = unpack(fmu, tmp / fmu.stem)
    run = run_host(exe, [f"load 0 {u.dir} {u.id}", f"inst 0 x {u.guid} 0", "setup 0 0", "enter 0", "exit 0",
                         f"run 0 0 0.01 {steps} {tmp / fmu.stem}.csv {u.vr[u.outputs[0]]}", "term 0", "free 0"],
                   tmp, timeout=600)
    return cell(run.calls("inst") == ["ok"], run.calls("run") == ["0"], run.returncode == 0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu-dir", default=str(ROOT / "fmus"), help="folder of the built FMUs (default fmus/)")
    ap.add_argument("--steps", type=int, default=50, help="steps of 0.01 s per run (default 50)")
    a = ap.parse_args(argv)
    fmu_dir = Path(a.fmu_dir)
    missing = [n for n in FMUS if not (fmu_dir / f"{n}.fmu").exists()]
    if missing or not (fmu_dir / "AresI.ssp").exists():
        print(f"host_matrix: {fmu_dir}: FMUs not built ({', '.join(missing) or 'AresI.ssp'}); "
              "run `python3 build_fmus.py` first", file=sys.stderr)
        return 2
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "aresi-cosim"
    pythons = {f"fmpy, CPython {sys.version.split()[0]}": sys.executable}
    for v in ("3.12", "3.13"):
        py = cache / f"test-host-{v}" / "bin" / "python"
        pythons[f"fmpy, CPython {v}"] = str(py) if (cache / f"test-host-{v}" / ".complete").exists() else ""
    columns = ["C host, empty environment", *pythons, "libcosim (AresI.ssp)", "ecos (AresI.ssp)"]
    rows = {n: {} for n in FMUS}
    with tempfile.TemporaryDirectory(prefix="aresi-hosts-") as tmp:
        tmp = Path(tmp)
        exe = compile_host(tmp)
        for n in FMUS:
            rows[n][columns[0]] = c_host(exe, fmu_dir / f"{n}.fmu", tmp, a.steps)
            for label, py in pythons.items():
                rows[n][label] = python_host(py, FMPY, fmu_dir / f"{n}.fmu", a.steps) if py else \
                    "not run (run the test suite once to make this venv)"
        for label, script in (("libcosim (AresI.ssp)", LIBCOSIM), ("ecos (AresI.ssp)", ECOS)):
            result = python_host(sys.executable, script, fmu_dir / "AresI.ssp", a.steps)
            for n in FMUS:
                rows[n][label] = result if n in ROLES else "(not in the SSP)"
    print("| FMU | " + " | ".join(columns) + " |")
    print("|---" * (len(columns) + 1) + "|")
    for n in FMUS:
        print(f"| {n} | " + " | ".join(rows[n][c] for c in columns) + " |")
    print(f"\nEach cell: loads/steps ({a.steps} x 0.01 s)/exits with status 0.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
