"""AresISystem.fmu, the whole nominal system as one FMU (fmu-manipulation-toolbox's container around
the five role FMUs): what it exposes, and its 120 s nominal in fmpy and in our C host against our own
master's `aresi run nominal`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from aresi_cosim.orchestrator.aresi import run
from aresi_cosim.orchestrator.aresi.exports.system_fmu import INPUTS, OUTPUTS, PARAMETERS

from .c_host import blas_env, compile_host, run_host, unpack

TRAJECTORY = [f"vehicle.{n}" for n in ("r_eci_x", "r_eci_y", "r_eci_z")]
COMPARED = [*TRAJECTORY, "vehicle.altitude", "vehicle.mach", "vehicle.qbar", "vehicle.q1", "vehicle.q4",
            "controller.delta_z_cmd", "rcs.T_rcs", "flex.theta_b_y"]


@pytest.fixture(scope="module")
def system(fmu_dir):
    return fmu_dir / "AresISystem.fmu"


@pytest.fixture(scope="module")
def master(fmu_dir):
    """`aresi run nominal` through the FMUs, our Jacobi master, 120 s."""
    return run("nominal", backend="fmu", fmu_dir=fmu_dir)


def test_it_validates_and_exposes_outputs_parameters_units_and_a_default_experiment(system):
    assert validate_fmu(str(system)) == []
    md = read_model_description(str(system))
    by_name = {v.name: v for v in md.modelVariables}
    for role, names in OUTPUTS.items():
        for n in names:
            assert by_name[f"{role}.{n}"].causality == "output"
    for role, names in PARAMETERS.items():
        for n in names:
            assert by_name[f"{role}.{n}"].causality == "parameter"
    for role, names in INPUTS.items():
        for n in names:
            assert by_name[f"{role}.{n}"].causality == "input"
    assert by_name["vehicle.altitude"].unit == "ft" and by_name["vehicle.qbar"].unit == "psf"
    assert by_name["rcs.T_rcs"].unit == "ft*lbf" and by_name["vehicle.thrust_scale"].unit == "1"
    ft = next(u for u in md.unitDefinitions if u.name == "ft")
    assert ft.baseUnit.m == 1 and abs(ft.baseUnit.factor - 0.3048) < 1e-15
    assert float(md.defaultExperiment.stopTime) == 120.0 and float(md.defaultExperiment.stepSize) == 0.01
    assert md.license == "BSD-3-Clause"


def _distance(a, b):
    return np.sqrt(sum((a[k] - b[k]) ** 2 for k in TRAJECTORY))


@pytest.mark.slow
def test_its_120_s_nominal_in_fmpy_and_in_a_c_host_matches_aresi_run_nominal(system, master, tmp_path):
    """The container runs the same FMUs with the same Jacobi coupling as our master: the trajectory
    agrees to within 0.1 % of the distance flown (measured: far closer, see the assertion)."""
    ref = {k: master[k] for k in COMPARED}
    fmpy_run = simulate_fmu(str(system), stop_time=120.0, step_size=0.01, output_interval=0.01, output=COMPARED,
                            fmi_type="CoSimulation")
    assert np.allclose(fmpy_run["time"][1:], master.time[1:], atol=1e-9)

    host = compile_host(tmp_path)
    u = unpack(system, tmp_path / "sys")
    csv = tmp_path / "sys.csv"
    vrs = " ".join(str(u.vr[n]) for n in COMPARED)
    c = run_host(host, [f"load 0 {u.dir} {u.id}", f"inst 0 sys {u.guid} 0", "setup 0 0", "enter 0", "exit 0",
                        f"run 0 0 0.01 12000 {csv} {vrs}", "term 0", "free 0"], tmp_path, timeout=900,
                 env=blas_env())
    assert c.returncode == 0, c.stderr[-2000:]
    assert c.calls("run") == ["0"], c.lines[-5:]
    data = np.loadtxt(csv, delimiter=",")
    c_run = {n: data[:, 1 + k] for k, n in enumerate(COMPARED)}

    flown = float(np.max(np.sqrt(sum((master[k] - master[k][0]) ** 2 for k in TRAJECTORY))))
    fm = {k: fmpy_run[k][1:] for k in COMPARED}
    mr = {k: v[1:] for k, v in ref.items()}
    d_fmpy = float(np.max(_distance(fm, mr)))
    d_c = float(np.max(_distance(c_run, mr)))
    assert d_fmpy <= 1e-3 * flown and d_c <= 1e-3 * flown, (d_fmpy, d_c, flown)
    for k in COMPARED:  # fmpy and the C host run the very same container: the same numbers
        np.testing.assert_array_equal(c_run[k], fm[k], err_msg=k)
    # what the README states of it is what this measures
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert f"stays within {d_fmpy:.0f} ft ({100 * d_fmpy / flown:.2f} % of the distance flown)" in readme, d_fmpy
    print(f"\nsystem FMU vs aresi run nominal: max distance {d_fmpy:.3g} ft over {flown:.0f} ft flown "
          f"({100 * d_fmpy / flown:.2g} %); altitude at 120 s {fm['vehicle.altitude'][-1]:.3f} vs "
          f"{mr['vehicle.altitude'][-1]:.3f} ft")


@pytest.mark.slow
def test_an_exposed_parameter_reaches_its_fmu(system, fmu_dir):
    """vehicle.thrust_scale = 0.9 set on the container changes the flight as the same override does
    in our master."""
    ours = run("nominal", backend="fmu", fmu_dir=fmu_dir, stop_time=20.0,
               overrides={"vehicle": {"thrust_scale": 0.9}})
    theirs = simulate_fmu(str(system), stop_time=20.0, step_size=0.01, output_interval=0.01,
                          start_values={"vehicle.thrust_scale": 0.9}, output=["vehicle.altitude"],
                          fmi_type="CoSimulation")
    nominal = simulate_fmu(str(system), stop_time=20.0, step_size=0.01, output_interval=0.01,
                           output=["vehicle.altitude"], fmi_type="CoSimulation")
    effect = nominal["vehicle.altitude"][-1] - theirs["vehicle.altitude"][-1]
    assert effect > 100.0  # 10 % less thrust: hundreds of feet lower at 20 s
    # the same effect as in our master, to 0.1 % of it (the two couplings differ by millifeet)
    assert abs(theirs["vehicle.altitude"][-1] - ours["vehicle.altitude"][-1]) < 1e-3 * effect


@pytest.mark.slow
def test_it_stands_behind_the_same_guard_as_the_role_fmus(system, tmp_path):
    """A double fmi2FreeInstance (FMI++ makes one), calls after the free and calls the state machine
    forbids: each one message and fmi2Error, the host exits 0. The container's start-up traces, which it
    logs as a warning and an error, reach only a host that asked for every message, as information."""
    host = compile_host(tmp_path)
    u = unpack(system, tmp_path / "sys")
    script = [f"load 0 {u.dir} {u.id}", f"inst 0 s {u.guid} 0", "step 0 0 0.01", "setup 0 0", "enter 0", "exit 0",
              "step 0 0 0.01", f"getr 0 {u.vr['vehicle.altitude']}", "free 0", "free 0", "step 0 0.01 0.01"]
    run = run_host(host, script, tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("step") == ["3", "0", "3"], run.lines
    errors = run.logs(r"^LOG s [34] ")
    assert len(errors) == 3, errors
    assert "fmi2DoStep is not allowed in the state 'instantiated'" in errors[0]
    assert "fmi2FreeInstance: the instance 's' was freed" in errors[1]
    assert "fmi2DoStep: the instance 's' was freed" in errors[2]
    assert not run.logs(r"Solver configure|FMUContainer"), run.lines  # debug logging off
    verbose = run_host(host, [f"load 0 {u.dir} {u.id}", f"inst 0 s {u.guid} 1", "free 0"], tmp_path)
    assert [ln.split(" ", 4)[2:4] for ln in verbose.logs(r"Solver configure")] == [["0", "logAll"]]


@pytest.mark.slow
def test_fmpy_freeing_it_twice_is_one_message_not_a_crash(system, tmp_path):
    import subprocess
    import sys
    code = f"""
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
md = read_model_description({str(system)!r})
f = FMU2Slave(guid=md.guid, unzipDirectory=extract({str(system)!r}), modelIdentifier="AresISystem", instanceName="s")
f.instantiate()
f.freeInstance()
f.freeInstance()
print("survived")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "survived" in done.stdout, (done.returncode, done.stderr[-1500:])
