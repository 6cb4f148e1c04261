"""FMU call statuses (issue 10): warning, discard, error and fatal from each kind of call, an
exception inside a Python FMU's do_step, and a GUID the binary does not know.

The faulty FMU is compiled C (c_fmu.py): pythonfmu can return neither fmi2Warning nor a
discard with fmi2Terminated, and does not check the GUID.
"""

from __future__ import annotations

import csv
import json

import pytest

from aresi_cosim.orchestrator.cosim.backends.fmu import FmuDiscard, FmuError
from aresi_cosim.orchestrator.cli import main
from aresi_cosim.orchestrator.cosim.ssp import write_ssp
from aresi_cosim.orchestrator.cosim.system import System
from aresi_cosim.orchestrator.cosim.wiring import Connection

from . import c_fmu, foreign_fmus

pytestmark = pytest.mark.skipif(c_fmu.compiler() is None, reason="needs a C compiler to build the faulty FMU")

CALLS = {"enter_init": 1, "exit_init": 2, "do_step": 3, "get_real": 4, "set_real": 5}
STATUS = {"warning": 1, "discard": 2, "error": 3, "fatal": 4}


@pytest.fixture(scope="module")
def faulty(tmp_path_factory):
    return c_fmu.build(tmp_path_factory.mktemp("faulty"))


def _ssp(tmp_path, faulty, call, status, fail_time=0.5, terminate=0, chained=False):
    """One Faulty instance `f` (its input held at 0), or with chained=True a healthy `a` feeding
    f.u, so that fmi2SetReal is the master's connection writer."""
    fault = {"fail_call": CALLS[call], "fail_status": STATUS[status], "fail_time": fail_time, "terminate": terminate}
    if chained:
        comps = [("a", faulty, {}), ("f", faulty, fault)]
        conns = [Connection("a", "y", "f", "u")]
        comps[0][2]["u"] = 0.0
    else:
        comps, conns = [("f", faulty, {**fault, "u": 0.0})], []
    return write_ssp(tmp_path / "faulty.ssp", "Faulty", comps, conns, 0.0, 1.0, 0.1)


@pytest.mark.parametrize("call", ["do_step", "get_real", "set_real", "enter_init", "exit_init"])
def test_a_warning_is_passed_on_and_the_run_goes_on(tmp_path, faulty, call):
    t_fail = 0.0 if call.endswith("_init") else 0.5
    with System.from_ssp(_ssp(tmp_path, faulty, call, "warning", fail_time=t_fail, chained=call == "set_real")) as s:
        res = s.simulate(record={"f": ["y"]})
    assert res.time[-1] == pytest.approx(1.0) and res["f.y"][-1] == pytest.approx(1.0)
    fname = {"do_step": "fmi2DoStep", "get_real": "fmi2GetReal", "set_real": "fmi2SetReal",
             "enter_init": "fmi2EnterInitializationMode", "exit_init": "fmi2ExitInitializationMode"}[call]
    msgs = [e["message"] for e in res.fmu_log if e["instance"] == "f"]
    assert any(f"Faulty: {fname} returns warning" in m for m in msgs), msgs
    assert any(m == f"{fname} returned fmi2Warning" for m in msgs), msgs
    assert all(e["status"] == "warning" for e in res.fmu_log)


def test_a_discarded_step_ends_the_run_with_the_results_kept(tmp_path, faulty):
    with System.from_ssp(_ssp(tmp_path, faulty, "do_step", "discard")) as s:
        with pytest.raises(FmuDiscard, match=r"f \(Faulty.fmu\): fmi2DoStep from t = 0.5 s by 0.1 s returned "
                           r"fmi2Discard: the FMU could not complete the step; its last successful time is 0.5 s -- "
                           r"FMU log: \[discard\] Faulty: fmi2DoStep returns discard at t = 0.5 s") as ei:
            s.simulate(record={"f": ["y"]})
    part = ei.value.partial_results
    assert part.time[-1] == pytest.approx(0.5) and part["f.y"][-1] == pytest.approx(0.5)


def test_a_request_to_terminate_ends_the_run_cleanly_at_the_last_point(tmp_path, faulty):
    """fmi2Discard with fmi2Terminated true is the FMU asking to end, as FMI 2.0 allows: no error, the
    point at 0.5 s kept, and who asked is said."""
    with System.from_ssp(_ssp(tmp_path, faulty, "do_step", "discard", terminate=1)) as s:
        res = s.simulate(record={"f": ["y"]})
    assert res.time[-1] == pytest.approx(0.5) and res["f.y"][-1] == pytest.approx(0.5)
    assert len(res.time) == 6
    ended = res.terminated_by
    assert ended["instance"] == "f" and ended["time_s"] == pytest.approx(0.5)
    assert ended["last_successful_time_s"] == pytest.approx(0.5)
    assert ended["message"].startswith("f (Faulty.fmu) asked to end the simulation at t = 0.5 s (fmi2DoStep "
                                       "returned fmi2Discard with fmi2Terminated)")


def test_a_request_to_terminate_after_a_completed_step_keeps_the_point_it_reached(tmp_path, faulty):
    """An FMU that completes its step to 0.6 s and then asks to end (its last successful time 0.6 s):
    the point at 0.6 s is the run's last, with a healthy FMU beside it that made the same step."""
    fault = {"fail_call": CALLS["do_step"], "fail_status": STATUS["discard"], "fail_time": 0.5, "terminate": 2}
    ssp = write_ssp(tmp_path / "t.ssp", "T", [("a", faulty, {"u": 0.0}), ("f", faulty, {**fault, "u": 0.0})], [],
                    0.0, 1.0, 0.1)
    with System.from_ssp(ssp) as s:
        res = s.simulate(record={"a": ["y"], "f": ["y"]})
    assert len(res.time) == 7 and res.time[-1] == pytest.approx(0.6)
    assert res["f.y"][-1] == pytest.approx(0.6) and res["a.y"][-1] == pytest.approx(0.6)
    ended = res.terminated_by
    assert ended["instance"] == "f" and ended["time_s"] == pytest.approx(0.6)
    assert ended["last_successful_time_s"] == pytest.approx(0.6)
    assert ended["message"].startswith("f (Faulty.fmu) asked to end the simulation at t = 0.6 s after its step "
                                       "from 0.5 s completed (fmi2DoStep returned fmi2Discard with fmi2Terminated)")


@pytest.mark.parametrize("status", ["error", "fatal"])
@pytest.mark.parametrize("call, fname, t_fail, t_last", [
    ("do_step", "fmi2DoStep", 0.5, 0.5),
    ("get_real", "fmi2GetReal", 0.5, 0.4),   # the point at 0.5 s could not be read, so 0.4 s is the last
    ("set_real", "fmi2SetReal", 0.5, 0.4),
])
def test_an_error_or_fatal_status_names_the_fmu_the_call_and_the_time(tmp_path, faulty, status, call, fname,
                                                                       t_fail, t_last):
    with System.from_ssp(_ssp(tmp_path, faulty, call, status, chained=call == "set_real")) as s:
        with pytest.raises(FmuError, match=rf"f \(Faulty.fmu\): {fname} at t = {t_fail:g} s failed: {fname} failed "
                           rf"with status {STATUS[status]} \({status}\)\. -- FMU log: \[{status}\] Faulty: "
                           rf"{fname} returns {status} at t = {t_fail:g} s") as ei:
            s.simulate(record={"f": ["y"]})
        assert s.slaves["f"].errored == (status == "error") and s.slaves["f"].fatal == (status == "fatal")
    part = ei.value.partial_results
    assert part.time[-1] == pytest.approx(t_last)


@pytest.mark.parametrize("call, fname", [("enter_init", "fmi2EnterInitializationMode"),
                                         ("exit_init", "fmi2ExitInitializationMode")])
def test_an_error_in_initialization_leaves_no_results(tmp_path, faulty, call, fname):
    with System.from_ssp(_ssp(tmp_path, faulty, call, "error", fail_time=0.0)) as s:
        with pytest.raises(FmuError, match=rf"f \(Faulty.fmu\): {fname} at t = 0 s failed") as ei:
            s.simulate(record={"f": ["y"]})
    assert len(ei.value.partial_results.time) == 0


def test_a_description_with_another_guid_is_refused_at_instantiation(tmp_path):
    fmu = c_fmu.build(tmp_path, guid_in_description="{00000000-1111-2222-3333-444444444444}")
    ssp = write_ssp(tmp_path / "g.ssp", "G", [("f", fmu, {"u": 0.0})], [], 0.0, 1.0, 0.1)
    with pytest.raises(FmuError, match=r"f \(Faulty.fmu\): fmi2Instantiate failed: .* FMU log: \[error\] Faulty: "
                       r"GUID \{00000000-1111-2222-3333-444444444444\} does not match this binary's"):
        System.from_ssp(ssp)


def test_an_edited_description_of_our_own_fmu_is_refused(fmu_dir, tmp_path):
    import re
    import zipfile
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave
    bad = tmp_path / "AresiRCS.fmu"
    with zipfile.ZipFile(fmu_dir / "AresiRCS.fmu") as src, zipfile.ZipFile(bad, "w") as dst:
        for i in src.infolist():
            data = src.read(i.filename)
            if i.filename == "modelDescription.xml":
                data = re.sub(rb'guid="[^"]*"', b'guid="{00000000-0000-0000-0000-000000000000}"', data)
            dst.writestr(i, data)
    with pytest.raises(FmuError, match=r"rcs \(AresiRCS.fmu\): fmi2Instantiate failed: .*fmi2Instantiate: GUID "
                       r"\{00000000-0000-0000-0000-000000000000\} does not match this FMU's \{[0-9a-f-]+\} \(the "
                       r"model description belongs to another build\)"):
        FmuSlave(bad, "rcs")


def test_an_exception_inside_a_python_fmu_step_is_reported_with_its_text(tmp_path):
    sleeper = foreign_fmus.build("Sleeper", tmp_path / "b")
    ssp = write_ssp(tmp_path / "r.ssp", "R", [("s", sleeper, {"t_raise": 0.3})], [], 0.0, 1.0, 0.1)
    with System.from_ssp(ssp) as s:
        with pytest.raises(FmuError, match=r"s \(Sleeper.fmu\): fmi2DoStep at t = 0.3 s failed: .*status 4 \(fatal\)"
                           r".*Sleeper: lookup table exhausted") as ei:
            s.simulate(record={"s": ["y"]})
    assert ei.value.partial_results.time[-1] == pytest.approx(0.3)


def test_cli_passes_warnings_on_and_reports_an_error_in_one_line(tmp_path, faulty, capsys):
    ok = _ssp(tmp_path, faulty, "do_step", "warning")
    assert main(["run", "--ssp", str(ok), "--out", str(tmp_path / "w"), "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "FMU f at t = 0.5 s [warning] Faulty: fmi2DoStep returns warning at t = 0.5 s as configured" in err
    summary = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert summary["complete"] is True and any("returns warning" in e["message"] for e in summary["fmu_log"])

    bad_dir = tmp_path / "e"
    (tmp_path / "e.ssp").write_bytes(_ssp(tmp_path, faulty, "do_step", "error").read_bytes())
    assert main(["run", "--ssp", str(tmp_path / "e.ssp"), "--out", str(bad_dir), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("aresi: error: f (Faulty.fmu): fmi2DoStep at t = 0.5 s failed")
    assert "Traceback" not in err[0] and "results up to t = 0.5 s kept" in err[0]
    summary = json.loads((bad_dir / "summary.json").read_text())
    assert summary["complete"] is False and summary["stop_time_s"] == pytest.approx(0.5)
    with open(bad_dir / "results.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert float(rows[-1][0]) == pytest.approx(0.5) and len(rows) == 7
