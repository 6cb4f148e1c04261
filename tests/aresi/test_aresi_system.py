"""The Ares-I system as SSP, in libcosim; swapping FMUs into roles; scenario files and events."""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import ROLES, ScenarioError, load_scenario, run
from aresi_cosim.orchestrator.cli import main
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import WiringError
from aresi_cosim.orchestrator.cosim.errors import InvalidInput

STATE = ["altitude", "v_rel", "q1", "q2", "q3", "q4", "r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y",
         "v_eci_z"]


@pytest.mark.slow  # another importer: libcosim flies the SSP
def test_exported_ssp_runs_in_libcosim_and_agrees_with_our_jacobi_run(fmu_dir):
    """20 s of flight (vertical rise, roll maneuver, pitch-over) at 0.01 s. libcosim moves values between
    FMUs only after each step, so every direct-feedthrough link (guidance -> controller -> rcs ->
    vehicle) lags one step behind ours; measured: 0.027 ft in altitude, 0.003 ft/s in speed, 9.7e-5 in
    the quaternion. Bounds: 0.5 ft, 0.1 ft/s, 1e-3."""
    pytest.importorskip("libcosimpy")
    ssp = fmu_dir / "AresI.ssp"
    out = subprocess.run([sys.executable, "-m", "aresi_cosim.orchestrator.cosim.libcosim_run", str(ssp), "--stop-time", "20",
                          "--get", ",".join(f"vehicle.{n}" for n in STATE)], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    theirs = json.loads(out.stdout.strip().splitlines()[-1])["values"]
    with System.from_ssp(ssp) as s:
        ours = s.simulate(20.0, record={"vehicle": STATE})
    fin = {k: float(v[-1]) for k, v in ours.columns.items()}
    assert fin["vehicle.altitude"] > 3000.0  # it flew
    assert abs(theirs["vehicle.altitude"] - fin["vehicle.altitude"]) < 0.5
    assert abs(theirs["vehicle.v_rel"] - fin["vehicle.v_rel"]) < 0.1
    for k in ("q1", "q2", "q3", "q4"):
        assert abs(theirs[f"vehicle.{k}"] - fin[f"vehicle.{k}"]) < 1e-3
    for k in ("r_eci_x", "r_eci_y", "r_eci_z"):
        assert abs(theirs[f"vehicle.{k}"] - fin[f"vehicle.{k}"]) < 1.0
    # as docs/orchestration.md states them
    doc = " ".join((Path(__file__).resolve().parents[2] / "docs" / "orchestration.md").read_text().split())
    said = re.search(r"agree to ([\d.]+) ft in altitude and (\d)e-(\d) in the attitude quaternion", doc)
    assert said and f"{abs(theirs['vehicle.altitude'] - fin['vehicle.altitude']):.2f}" == said[1]
    dq = max(abs(theirs[f"vehicle.{k}"] - fin[f"vehicle.{k}"]) for k in ("q1", "q2", "q3", "q4"))
    assert f"{dq:.0e}" == f"{said[2]}e-0{said[3]}"


def test_ssp_run_equals_the_scenario_run(fmu_dir):
    """The exported system, run from its .ssp through fmpy, is the nominal scenario bit for bit."""
    with System.from_ssp(fmu_dir / "AresI.ssp") as s:
        a = s.simulate(3.0, record={"vehicle": STATE})
    b = run("nominal", stop_time=3.0, backend="fmu", fmu_dir=fmu_dir, record={"vehicle": STATE})
    for k in a.columns:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def _edited_copy(src, dst, edit):
    """A copy of an FMU whose modelDescription.xml went through edit(root)."""
    with zipfile.ZipFile(src) as zf:
        entries = {i.filename: zf.read(i.filename) for i in zf.infolist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    edit(root)
    buf = io.BytesIO()
    ET.ElementTree(root).write(buf, encoding="UTF-8", xml_declaration=True)
    entries["modelDescription.xml"] = buf.getvalue()
    with zipfile.ZipFile(dst, "w") as zf:
        for n, d in entries.items():
            zf.writestr(n, d)
    return dst


def _set_unit(name, unit, base=None):
    def edit(root):
        if base is not None:
            ET.SubElement(ET.SubElement(root.find("UnitDefinitions"), "Unit", {"name": unit}), "BaseUnit", base)
        for sv in root.iter("ScalarVariable"):
            if sv.get("name") == name:
                sv.find("Real").set("unit", unit)
    return edit


def test_swap_by_cli_runs_the_degraded_rcs(fmu_dir, tmp_path):
    out = tmp_path / "deg"
    assert main(["run", "nominal", "--set", f"rcs={fmu_dir / 'AresiRCSDegraded.fmu'}", "--fmu-dir", str(fmu_dir),
                 "--stop-time", "12", "--out", str(out), "--no-plots", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] and not s["loss_of_control"]
    import csv
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    t_rcs = np.array([float(r["rcs.T_rcs"]) for r in rows])
    assert 0 < np.abs(t_rcs).max() <= 0.25 * 3300 * 9 * 2 * (1 + 1e-12)


def test_swap_refuses_an_fmu_that_cannot_fill_the_role(fmu_dir, tmp_path, capsys):
    # an RCS whose torque output is declared in lbf (a force) and a controller in the RCS role
    bad_unit = _edited_copy(fmu_dir / "AresiRCS.fmu", tmp_path / "BadUnit.fmu", _set_unit("T_rcs", "lbf2", {"kg": "1", "m": "1", "s": "-2", "factor": "4.4482216152605"}))
    code = main(["run", "nominal", "--set", f"rcs={bad_unit}", "--fmu-dir", str(fmu_dir), "--stop-time", "1",
                 "--out", str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "BadUnit.fmu cannot be the rcs: 'T_rcs' has unit 'lbf2', the role needs 'ft*lbf'" in err
    with pytest.raises(WiringError) as ei:
        run("nominal", stop_time=1.0, backend="fmu", fmu_dir=fmu_dir, swaps={"rcs": fmu_dir / "AresiController.fmu"})
    msg = str(ei.value)
    for problem in ("no variable 'T_disturbance' (input, ft*lbf)", "no variable 'T_rcs' (output, ft*lbf)",
                    "'T_rcs_cmd' is output, the role needs input"):
        assert problem in msg
    assert not (tmp_path / "o" / "summary.json").exists()


def test_swap_converts_a_compatible_unit(fmu_dir, tmp_path):
    """A replacement declaring the same quantity in another unit is accepted and converted: an RCS
    whose command input is declared in N*m receives the controller's ft*lbf times 1.3558."""
    edit = _set_unit("T_rcs_cmd", "N*m", {"kg": "1", "m": "2", "s": "-2"})
    nm = _edited_copy(fmu_dir / "AresiRCS.fmu", tmp_path / "NmRCS.fmu", edit)
    a = run("nominal", stop_time=8.0, backend="fmu", fmu_dir=fmu_dir, record={"controller": ["T_rcs_cmd"],
                                                                             "rcs": ["T_rcs_cmd"]},
            swaps={"rcs": nm})
    cmd, got = a["controller.T_rcs_cmd"], a["rcs.T_rcs_cmd"]
    assert np.abs(cmd).max() > 1000.0
    np.testing.assert_allclose(got, cmd * 1.3558179483314004, rtol=1e-12)


def test_scenario_file_with_events(tmp_path):
    p = tmp_path / "fail.toml"
    p.write_text('description = "RCS fails at 10 s"\nstop_time = 12.0\n\n[[events]]\ntime = 10.0\nset = "rcs.T_max"\n'
                 'value = 0.0\n')
    out = tmp_path / "run"
    assert main(["run", str(p), "--backend", "inprocess", "--out", str(out), "--no-plots", "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"] == "fail"
    assert s["events"] == [{"time_s": 10.0, "target": "rcs.T_max", "value": 0.0}]
    res = run(load_scenario(p), record={"rcs": ["T_rcs"], "controller": ["T_rcs_cmd"]}, backend="inprocess")
    t, trcs = res.time, res["rcs.T_rcs"]
    assert np.abs(trcs[t < 10.0]).max() > 1e3  # the roll maneuver (from 6 s) is flown until the failure
    assert np.all(trcs[t >= 10.0 - 1e-9] == 0.0)
    assert np.abs(res["controller.T_rcs_cmd"][t >= 10.0]).max() > 1e3  # the command goes on, unanswered


@pytest.mark.parametrize("text, message", [
    ('stop_time = "long"', "stop_time: 'long' is not a finite number"),
    ("[parameters.engine]\nthrust = 1.0", r"\[parameters.engine\]: unknown instance"),
    ("colour = 1", "unknown key"),
    ('[[events]]\ntime = 500.0\nset = "rcs.T_max"\nvalue = 0.0', "outside the run"),
    ('[components]\nrcs = "NoSuchFMU"', None),
    ("stop_time = = 3", "malformed TOML"),
])
def test_bad_scenario_files_are_named(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    if message is None:  # a well-formed file naming an FMU that was never built
        with pytest.raises(ScenarioError, match="unknown component 'NoSuchFMU'"):
            run(load_scenario(p), stop_time=0.1, backend="inprocess")
        return
    with pytest.raises(ScenarioError, match=message) as ei:
        load_scenario(p)
    assert str(p) in str(ei.value)


def test_event_on_a_fixed_parameter_is_refused_before_step_0(tmp_path):
    p = tmp_path / "fixed.toml"
    p.write_text('stop_time = 1.0\n[[events]]\ntime = 0.5\nset = "vehicle.thrust_scale"\nvalue = 0.5\n')
    with pytest.raises(InvalidInput, match=r"fixed.toml: events\[0\] \(set vehicle.thrust_scale\): vehicle.thrust_scale "
                                           r"cannot be set: it is a fixed parameter"):
        run(load_scenario(p), backend="inprocess")


def test_describe_prints_the_interface(fmu_dir, capsys):
    assert main(["describe", str(fmu_dir / "AresiRCS.fmu")]) == 0
    out = capsys.readouterr().out
    assert "AresiRCS  (FMI 2.0, co-simulation)" in out
    line = next(ln for ln in out.splitlines() if ln.startswith("T_rcs "))
    assert line.split()[1:5] == ["output", "continuous", "Real", "ft*lbf"]
    assert main(["describe", str(fmu_dir / "nope.fmu")]) == 2


def test_cli_runs_an_ssp(fmu_dir, tmp_path):
    out = tmp_path / "ssp"
    assert main(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--stop-time", "0.5", "--out", str(out),
                 "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["system"] == "AresI" and s["complete"] and s["stop_time_s"] == pytest.approx(0.5)
    assert set(s["fmu_sha256"]) == set(ROLES)
    assert s["final_values"]["vehicle.altitude"] > 300.0 and s["units"]["vehicle.altitude"] == "ft"


def test_an_ssp_run_prints_its_final_values_as_a_table_and_json_on_request(fmu_dir, tmp_path, capsys):
    from aresi_cosim.orchestrator.cli.terminal import FINAL_ROWS
    out = tmp_path / "ssp"
    assert main(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--stop-time", "0.5", "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    s = json.loads((out / "summary.json").read_text())
    assert printed[0].startswith("AresI (fmu), complete: 0.5 s simulated at 0.01 s steps")
    assert printed[1].split() == ["signal", "final", "value", "unit"]
    rows = {line.split()[0]: line.split()[1:] for line in printed[2:2 + FINAL_ROWS]}
    assert len(rows) == FINAL_ROWS and rows["vehicle.altitude"] == [f"{s['final_values']['vehicle.altitude']:.6g}", "ft"]
    assert f"... and {len(s['final_values']) - FINAL_ROWS} more signals in summary.json" in printed
    assert main(["run", "--ssp", str(fmu_dir / "AresI.ssp"), "--stop-time", "0.5", "--out", str(tmp_path / "j"),
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["system"] == "AresI"


@pytest.mark.slow
def test_aerodynamic_extremes_count_only_the_points_in_flight():
    """On the pad the air speed is the wind's (about 1 ft/s) and alpha reads up to 90 deg: the
    summary's alpha, beta and Q-alpha extremes count only the points with at least 10 psf of dynamic
    pressure. Checked on the design-wind run against the arrays themselves."""
    import math

    from aresi_cosim.orchestrator.aresi.runs.outcomes import IN_FLIGHT_QBAR_PSF
    from aresi_cosim.orchestrator.aresi.runs.results import summary_of

    res = run("wind", backend="inprocess")
    s = summary_of(res)
    q, alpha, beta = res["vehicle.qbar"], res["vehicle.alpha"], res["vehicle.beta"]
    flying = q >= IN_FLIGHT_QBAR_PSF
    assert math.degrees(np.max(np.abs(alpha))) > 80.0  # what counting from t = 0 would report
    # 10 psf is about 92 ft/s at the pad: in flight from about 4.5 s on, at a liftoff thrust-to-weight of 1.55
    assert 3.5 < res.time[np.argmax(flying)] < 6.0
    assert s["max_abs_alpha_deg"] == pytest.approx(math.degrees(np.max(np.abs(alpha[flying]))), rel=1e-12)
    assert s["max_abs_beta_deg"] == pytest.approx(math.degrees(np.max(np.abs(beta[flying]))), rel=1e-12)
    assert s["max_abs_alpha_deg"] < 10.0 and s["max_abs_beta_deg"] < 10.0  # the design wind's few degrees
    qa = q * np.hypot(alpha, beta)
    assert s["max_q_alpha_psf_deg"] == pytest.approx(math.degrees(np.max(qa[flying])), rel=1e-12)
